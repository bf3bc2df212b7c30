"""Step 5: Ritz against finite elements against time integration (Fig. 5, section 6).

At the first natural frequency and a range of voltages: the one-mode Ritz model solved by
harmonic balance (section 4.3), the same model integrated in time (RK4, to a settled
steady state), and the non-linear FE model on the paper's mesh (3 elements on the patch,
10 elsewhere) integrated by Newmark.  Differences are relative to the Ritz balance.
"""

from __future__ import annotations

import numpy as np

from ..figures import new_figure, shade_extrapolated
from ..registry import StepOutput, Table, step

AGREEMENT = 5.0  # %: FE and Ritz differences below this count as the paper's "good agreement"


def _ritz(ctx, system, omega, voltages):
    """Smallest-amplitude HB steady state (the branch reached from rest) and its strain."""
    states = ctx.steady_states(system, 0, omega, voltages)
    return states.amplitude_at_point[:, 0], states.peak_strain[:, 0]


def _time_integration(ctx, system, frequency_hz, voltages):
    from ...integrate import simulate

    sim = simulate(ctx.rom(system, modes=(0,)), ctx.point, frequency_hz, voltages, tol=ctx.settings.ti_tol)
    return sim


def _finite_elements(ctx, system, frequency_hz, voltages):
    from ...fem import FEModel, amplitude_curve

    patch, other = ctx.settings.fe_elements
    model = FEModel.from_system(system, **_mesh_options(patch, other))
    return model, amplitude_curve(model, frequency_hz, voltages, ctx.point, **ctx.settings.fe_options)


def _mesh_options(patch, other):
    from ...fem.mesh import PAPER_OTHER_ELEMENTS, PAPER_PATCH_ELEMENTS

    if (patch, other) == (PAPER_PATCH_ELEMENTS, PAPER_OTHER_ELEMENTS):
        return {}
    return {"patch_elements": patch, "other_elements": other}


def peak_of_section_law(system) -> float:
    """Smallest ceramic strain at which a patched section's tangent dM/dkappa (U = 0) vanishes.

    Beyond it the moment-curvature law of the strain polynomial is past its peak; inf if the
    tangent never vanishes.
    """
    from ...system import segments

    strains = [np.inf]
    for seg in segments(system):
        sec = seg.section
        if not sec.is_active:
            continue
        m = sec.moment_law[:, 0]
        roots = np.roots([3 * m[3], 2 * m[2], m[1]]) if m[3] or m[2] else np.array([])
        real = np.abs(roots[np.isreal(roots)].real)
        strains.extend(real * sec.piezo_fibre)
    return float(min(strains))


def _relative(a, ref):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ref > 0, a / ref - 1, np.nan)


def _figure(ctx, voltages, curves, limit, dense, fe_label):
    fig, (ax, ax_d) = new_figure(2, 1, width=7.0, height=6.0, sharex=True,
                                 gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(dense[0], dense[1] * 1e3, color="C0", label="Ritz, one mode (harmonic balance)")
    ax.plot(voltages, curves["ti"] * 1e3, "s", mfc="none", color="C2", label="Ritz, one mode (time integration)")
    ax.plot(voltages, curves["fe"] * 1e3, "o", color="C3", ms=4, label=fe_label)
    ax.set_ylim(0, 1.3 * max(np.nanmax(dense[1]), limit) * 1e3)
    shade_extrapolated(ax, limit * 1e3, ctx.settings.weak_field_strain)
    ax.set_ylabel(f"amplitude at x = {ctx.point * 1e3:.0f} mm (mm)")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Amplitude vs voltage at the first natural frequency ({ctx.system.convention} convention)",
                 fontsize=9)
    ax_d.axhline(0.0, color="k", lw=0.6)
    ax_d.plot(voltages, 100 * curves["ti_diff"], "s-", mfc="none", color="C2", label="time integration − HB")
    ax_d.plot(voltages, 100 * curves["fe_diff"], "o-", color="C3", ms=4, label="FE − Ritz HB")
    ax_d.set_xlabel("voltage amplitude U0 (V)")
    ax_d.set_ylabel("difference (%)")
    ax_d.legend(fontsize=8)
    return fig


@step("verification", "Ritz vs finite elements vs time integration", paper="Fig. 5, section 6")
def ritz_fe_time(ctx) -> StepOutput:
    """Amplitude vs voltage at f1 by three methods, and their differences."""
    s = ctx.settings
    system = ctx.system
    omega = ctx.oscillator(system, 0).natural_frequency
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
    limit = ctx.amplitude_limit(system, 0)
    finite = np.isfinite(curves["fe_diff"])
    keys = {"f1": f1, "n_elements": model.mesh.n_elements, "u_max": float(voltages[-1]),
            "max_ti_percent": float(np.nanmax(np.abs(curves["ti_diff"])) * 100),
            "max_fe_percent": float(np.nanmax(np.abs(curves["fe_diff"])) * 100) if finite.any() else float("nan"),
            "fe_ok": int(sum(r.success for r in fe_runs)), "n_voltages": len(voltages),
            "fe_settled": int(sum(r.settled for r in fe_runs)),
            "max_strain": float(np.nanmax(hb_strain)), "law_peak_strain": peak_of_section_law(system)}
    failed = [u for u, r in zip(voltages, fe_runs) if not r.success]
    keys["fe_fail_u"] = float(min(failed)) if failed else float("nan")
    sentence = ("At {f1:.3f} Hz, integrating the one-mode equation in time reproduces its harmonic balance within "
                "{max_ti_percent:.2g} % up to {u_max:g} V, and the {n_elements}-element FE model (the paper's mesh) "
                "differs from the Ritz balance by at most {max_fe_percent:.2g} % ({fe_ok} of {n_voltages} FE runs "
                "succeeded, {fe_settled} settled)"
                + (", the good agreement of the paper's Fig. 5" if keys["max_fe_percent"] <= AGREEMENT
                   else ", less close than the paper's Fig. 5")
                + (".  From {fe_fail_u:.3g} V on the FE strains pass {law_peak_strain:.2e}, where the patched "
                   "section's moment-curvature law peaks (extrapolated region), and the FE runs fail" if failed else "")
                + ".  Peak ceramic strain of the Ritz states up to {max_strain:.2e}.")
    table = Table({"U0 (V)": voltages, "Ritz HB (m)": hb, "Ritz time integration (m)": curves["ti"], "FE (m)": fe,
                   "time integration - HB (%)": 100 * curves["ti_diff"], "FE - HB (%)": 100 * curves["fe_diff"],
                   "HB strain": hb_strain, "FE strain": [r.peak_strain for r in fe_runs]})
    data = {"frequency_hz": f1, "voltage_V": voltages, "ritz_hb_m": hb, "ritz_hb_peak_strain": hb_strain,
            "time_integration_m": curves["ti"], "time_integration_peak_strain": sim.peak_strain,
            "time_integration_settled": sim.settled, "fe_m": fe,
            "fe_peak_strain": [r.peak_strain for r in fe_runs], "fe_settled": [r.settled for r in fe_runs],
            "fe_messages": [r.message for r in fe_runs], "fe_elements": model.mesh.n_elements,
            "dense_voltage_V": dense[0], "dense_ritz_hb_m": dense[1]}
    return StepOutput(sentence, keys, data, table, _figure(ctx, voltages, curves, limit, dense,
                                                               f"FE, {model.mesh.n_elements} elements (Newmark)"))
