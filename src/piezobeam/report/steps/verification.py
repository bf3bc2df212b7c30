"""Step 5: Ritz against finite elements against time integration (Fig. 5, section 6).

At the first natural frequency and a range of voltages: the one-mode Ritz model solved by
harmonic balance (section 4.3), the same model integrated in time (RK4, to a settled
steady state), and the non-linear FE model on the paper's mesh (3 elements on the patch,
10 elsewhere) integrated by Newmark.  Differences are relative to the Ritz balance.
"""

from __future__ import annotations

import numpy as np

from ..figures import new_figure, shade_past_section_peak
from ..registry import StepOutput, Table, step

AGREEMENT = 5.0  # %: FE and Ritz differences below this count as the paper's "good agreement"


def _ritz(ctx, system, omega, voltages):
    """Smallest-amplitude HB steady state (the branch reached from rest) and its strain."""
    states = ctx.steady_states(system, 0, omega=omega, voltage=voltages)
    return states.amplitude_at_point[:, 0], states.peak_strain[:, 0]


def _time_integration(ctx, system, frequency_hz, voltages):
    from ...integrate import simulate

    sim = simulate(ctx.rom(system, modes=(0,)), point=ctx.point, frequency_hz=frequency_hz, voltage=voltages,
                   tol=ctx.settings.ti_tol)
    return sim


def _finite_elements(ctx, system, frequency_hz, voltages):
    from ...fem import FEModel, amplitude_curve

    patch, other = ctx.settings.fe_elements
    model = FEModel.from_system(system, **_mesh_options(patch, other))
    return model, amplitude_curve(model, frequency_hz=frequency_hz, voltages=voltages, point=ctx.point,
                                  **ctx.settings.fe_options)


def _mesh_options(patch, other):
    from ...fem.mesh import PAPER_OTHER_ELEMENTS, PAPER_PATCH_ELEMENTS

    if (patch, other) == (PAPER_PATCH_ELEMENTS, PAPER_OTHER_ELEMENTS):
        return {}
    return {"patch_elements": patch, "other_elements": other}


def fe_status(run) -> str:
    """'settled', 'unsettled' or 'failed', the state an FE run ended in."""
    return "failed" if not run.success else ("settled" if run.settled else "unsettled")


def _relative(a, ref):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ref > 0, a / ref - 1, np.nan)


def _figure(ctx, voltages, curves, limit, dense, fe_label, status):
    fig, (ax, ax_d) = new_figure(2, 1, width=7.0, height=6.0, sharex=True,
                                 gridspec_kw={"height_ratios": [2, 1]})
    settled = np.array([st == "settled" for st in status])
    unsettled = np.array([st == "unsettled" for st in status])
    ax.plot(dense[0], dense[1] * 1e3, color="C0", label="Ritz, one mode (harmonic balance)")
    ax.plot(voltages, curves["ti"] * 1e3, "s", mfc="none", color="C2", label="Ritz, one mode (time integration)")
    ax.plot(voltages[settled], curves["fe"][settled] * 1e3, "o", color="C3", ms=4, label=fe_label + ", settled")
    if unsettled.any():
        ax.plot(voltages[unsettled], curves["fe"][unsettled] * 1e3, "x", color="C3", ms=6,
                label=fe_label + ", not settled (not compared)")
    top = max(np.nanmax(dense[1]), np.nanmax(np.concatenate([curves["fe"], [0.0]]))) * 1e3
    ax.set_ylim(0, 1.3 * top)
    for u in voltages[np.array([st == "failed" for st in status])]:
        ax.axvline(u, color="C3", lw=0.6, ls=":")
    shade_past_section_peak(ax, dense[0], limit * 1e3)
    ax.set_ylabel(f"amplitude at x = {ctx.point * 1e3:.0f} mm (mm)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"Amplitude vs voltage at the first natural frequency ({ctx.system.convention} convention)"
                 + ("; dotted: FE run failed" if "failed" in status else ""), fontsize=9)
    ax_d.axhline(0.0, color="k", lw=0.6)
    ax_d.plot(voltages, 100 * curves["ti_diff"], "s-", mfc="none", color="C2", label="time integration − HB")
    ax_d.plot(voltages, 100 * np.where(settled, curves["fe_diff"], np.nan), "o-", color="C3", ms=4,
              label="FE − Ritz HB (settled runs)")
    ax_d.set_xlabel("voltage amplitude U0 (V)")
    ax_d.set_ylabel("difference (%)")
    ax_d.legend(fontsize=8)
    return fig


def _fe_sentence(keys, failed_reason) -> str:
    text = ("At {f1:.3f} Hz, integrating the one-mode equation in time reproduces its harmonic balance within "
            "{max_ti_percent:.2g} % up to {u_max:g} V.  Of {n_voltages} runs of the {n_elements}-element FE model "
            "(the paper's mesh), {fe_settled} settled")
    if keys["fe_settled"] > 0:
        text += (", and these differ from the Ritz balance by at most {max_fe_percent:.2g} % (at {max_fe_u:.3g} V)"
                 + (", the good agreement of the paper's Fig. 5" if keys["max_fe_percent"] <= AGREEMENT
                    else ", less close than the paper's Fig. 5"))
    if keys["fe_unsettled"] > 0:
        text += "; {fe_unsettled} did not settle within their period limit (not compared)"
    if keys["fe_failed"] > 0:
        text += "; {fe_failed} failed, from {fe_fail_u:.3g} V on (" + failed_reason + ")"
        if keys["fail_past_peak"]:
            text += (", where the strain of the Ritz state ({fail_strain:.2e}) is past the maximum of the "
                     "patched section's moment-curvature law at that voltage ({fail_law_strain:.2e}): the "
                     "finite elements localise the strain there and the weak-field law is extrapolated")
    return text + ".  Peak ceramic strain of the Ritz states up to {max_strain:.2e}."


@step("verification", "Ritz vs finite elements vs time integration", paper="Fig. 5, section 6",
      theories=("linear",),
      rests_on="the geometrically linear finite elements, the single-mode equation (26) and the fixed-step "
               "time integration")
def ritz_fe_time(ctx) -> StepOutput:
    """Amplitude vs voltage at f1 by three methods, and their differences."""
    s = ctx.settings
    system = ctx.system
    omega = ctx.oscillator(system, 0).natural_omega
    f1 = omega / (2 * np.pi)
    voltages = np.linspace(s.voltages[1] / s.ti_voltages, s.voltages[1], s.ti_voltages)
    hb, hb_strain = _ritz(ctx, system, omega, voltages)
    sim = _time_integration(ctx, system, f1, voltages)
    model, fe_runs = _finite_elements(ctx, system, f1, voltages)
    fe = np.array([r.amplitude_m for r in fe_runs])
    curves = {"ti": np.asarray(sim.amplitude_m), "fe": fe}
    curves["ti_diff"], curves["fe_diff"] = _relative(curves["ti"], hb), _relative(fe, hb)
    dense_u = np.linspace(0.0, s.voltages[1], s.n_voltages)
    dense = (dense_u, _ritz(ctx, system, omega, dense_u)[0])
    limit = ctx.amplitude_limit(system, 0, dense_u)
    law = ctx.section_peak_strain(system, voltages)
    status = [fe_status(r) for r in fe_runs]
    settled = np.array([st == "settled" for st in status])
    diff = np.abs(np.where(settled, curves["fe_diff"], np.nan))
    compared = np.isfinite(diff)
    keys = {"f1": f1, "n_elements": model.mesh.n_elements, "u_max": float(voltages[-1]),
            "max_ti_percent": float(np.nanmax(np.abs(curves["ti_diff"])) * 100),
            "max_fe_percent": float(np.nanmax(diff) * 100) if compared.any() else float("nan"),
            "max_fe_u": float(voltages[int(np.nanargmax(diff))]) if compared.any() else float("nan"),
            "n_voltages": len(voltages), "fe_settled": int(settled.sum()),
            "fe_unsettled": status.count("unsettled"), "fe_failed": status.count("failed"),
            "max_strain": float(np.nanmax(hb_strain))}
    failed = [i for i, st in enumerate(status) if st == "failed"]
    first = failed[0] if failed else None
    keys["fe_fail_u"] = float(voltages[first]) if failed else float("nan")
    keys["fail_strain"] = float(hb_strain[first]) if failed else float("nan")
    keys["fail_law_strain"] = float(law[first]) if failed else float("nan")
    keys["fail_past_peak"] = bool(failed and hb_strain[first] > law[first])
    reason = fe_runs[first].message.rstrip(".") if failed else ""
    sentence = _fe_sentence(keys, reason.replace("{", "(").replace("}", ")"))
    table = Table({"U0 (V)": voltages, "Ritz HB (m)": hb, "Ritz time integration (m)": curves["ti"], "FE (m)": fe,
                   "FE run": status,
                   "time integration - HB (%)": 100 * curves["ti_diff"], "FE - HB (%)": 100 * curves["fe_diff"],
                   "HB strain": hb_strain, "FE strain": [r.peak_strain for r in fe_runs]})
    data = {"frequency_hz": f1, "voltage_V": voltages, "ritz_hb_m": hb, "ritz_hb_peak_strain": hb_strain,
            "time_integration_m": curves["ti"], "time_integration_peak_strain": sim.peak_strain,
            "time_integration_settled": sim.settled, "fe_m": fe,
            "fe_peak_strain": [r.peak_strain for r in fe_runs], "fe_settled": [r.settled for r in fe_runs],
            "fe_messages": [r.message for r in fe_runs], "fe_status": status, "fe_elements": model.mesh.n_elements,
            "section_peak_strain": law, "ritz_hb_past_section_peak": hb_strain > law,
            "fe_past_section_peak": [bool(r.peak_strain > u) for r, u in zip(fe_runs, law)],
            "dense_voltage_V": dense[0], "dense_ritz_hb_m": dense[1]}
    return StepOutput(sentence, keys, data, table, _figure(ctx, voltages, curves, limit, dense,
                                                           f"FE, {model.mesh.n_elements} elements", status))
