"""Step: steady states by the multi-harmonic balance (piezobeam.mhb), sections 4.3, 6 and 7.

At 100 V near the first and second resonances the balance is continued through the band
with one mode at H = 1 (the single-harmonic polynomial's branches) and H = 5, and with four
coupled modes at H = 5.  For the asymmetric layout (the bottom patch shifted, as in step 7)
the mean, 2 Omega and 3 Omega of the balance are set against time integration from rest.
The finite elements (the paper's mesh, H = 3) are continued through the first resonance at
100 V and 90 V, where the Newmark runs of step 5 do not settle: the path, where Hill's
method finds it unstable, and how far its peak strain goes past the maximum of the patched
section's moment-curvature law.
"""

from __future__ import annotations

import math

import numpy as np

from ..figures import new_figure
from ..registry import StepOutput, Table, step

VOLTAGE = 100.0
FE_VOLTAGES = (100.0, 90.0)
FE_HARMONICS = 3
BANDS = ((0.98, 1.01), (0.95, 1.01))    # around f1 and f2, relative
FE_BAND = (0.97, 1.02)
ASYM_FREQUENCIES = (0.99, 1.0)           # relative to the asymmetric layout's f1
TI_TOL = 1e-9
MAX_INTERVALS = 3                        # unstable stretches of an FE path named in the text


def _folds(path):
    return [b for b in path.bifurcations if b.kind == "fold"]


def _summary(path) -> dict:
    i = int(np.argmax(path.amplitude_m))
    folds = _folds(path)
    return {"harmonics": path.harmonics, "points": path.size, "status": path.ending.value,
            "message": path.message, "unstable_points": int(np.count_nonzero(~path.stable)),
            "peak_hz": float(path.frequency_hz[i]), "peak_mm": float(path.amplitude_m[i] * 1e3),
            "peak_h3_mm": float(path.harmonics_m[i, 3] * 1e3) if path.harmonics >= 3 else math.nan,
            "fold_hz": [b.frequency_hz for b in folds], "fold_mm": [b.amplitude_m * 1e3 for b in folds],
            "highest_share": path.highest_share, "max_peak_strain": float(np.nanmax(path.peak_strain))
            if np.isfinite(path.peak_strain).any() else math.nan}


def _resonances(ctx):
    from ...mhb import frequency_response
    from ...mhb.models import ritz_model

    out, paths = [], []
    for k, rel in enumerate(BANDS):
        f = float(ctx.modes().omega[k] / (2 * np.pi))
        band = (rel[0] * f, rel[1] * f)
        one = ritz_model(ctx.rom(modes=(k,)), point=ctx.point)
        four = ritz_model(ctx.rom(modes=tuple(range(4))), point=ctx.point)
        runs = {"one mode, H = 1": frequency_response(one, voltage=VOLTAGE, band_hz=band, harmonics=1),
                "one mode, H = 5": frequency_response(one, voltage=VOLTAGE, band_hz=band, harmonics=5),
                "four modes, H = 5": frequency_response(four, voltage=VOLTAGE, band_hz=band, harmonics=5)}
        out.append({"mode": k + 1, "linear_hz": f, "band_hz": band,
                    "runs": {name: _summary(p) for name, p in runs.items()}})
        paths.append(runs)
    return out, paths


def _asymmetric(ctx):
    """Mean, 2 Omega, 3 Omega of the shifted layout: balance (H = 5) against time integration."""
    from ...integrate import simulate
    from ...mhb import voltage_response
    from ...mhb.models import ritz_model
    from .spectra import layouts

    s = ctx.settings
    system = layouts(ctx, s.patch_shift, s.weak_field_strain)[1]
    rom = ctx.rom(system, modes=tuple(range(s.spectrum_modes)))
    model = ritz_model(rom, point=ctx.point)
    f1 = float(ctx.modes(system).omega[0] / (2 * np.pi))
    freqs = np.array([r * f1 for r in ASYM_FREQUENCIES])
    rows = []
    sims = simulate(rom, point=ctx.point, frequency_hz=freqs, voltage=VOLTAGE, harmonics=5, tol=TI_TOL)
    for j, f in enumerate(freqs):
        path = voltage_response(model, frequency_hz=float(f), voltage_max=VOLTAGE, harmonics=5)
        hb = np.asarray(path.harmonics_m[-1])
        ti = np.abs(np.asarray(sims.harmonics)[j, :4]) if np.ndim(sims.harmonics) > 1 \
            else np.abs(np.asarray(sims.harmonics)[:4])
        rows.append({"frequency_hz": float(f), "hb_m": hb[:4].tolist(), "ti_m": ti.tolist(),
                     "hb_folds": len(_folds(path)), "hb_status": path.ending.value,
                     "settled": bool(np.all(sims.settled)),
                     "difference": [abs(a / b - 1) if b > 0 else math.nan for a, b in zip(hb[:4], ti)]})
    return {"shift_m": s.patch_shift, "f1_hz": f1, "modes": s.spectrum_modes, "rows": rows}


def _unstable_intervals(path):
    """[(first, last)] index ranges of the path's unstable points (Hill's method on every point)."""
    intervals, start = [], None
    for i, stable in enumerate(path.stable):
        if not stable and start is None:
            start = i
        if stable and start is not None:
            intervals.append((start, i - 1))
            start = None
    if start is not None:
        intervals.append((start, path.size - 1))
    return intervals


def _finite_elements(ctx):
    from ...fem import FEModel
    from ...mhb import frequency_response
    from ...mhb.models import fem_model
    from ...system.section import moment_peak_strain

    fe = FEModel.from_system(ctx.system)
    model = fem_model(fe, point=ctx.point)
    f1 = float(ctx.modes().omega[0] / (2 * np.pi))   # the exact f1: a band independent of ARPACK's start
    band = (FE_BAND[0] * f1, FE_BAND[1] * f1)
    max_steps = 150 if ctx.settings.quick else 300
    runs, paths = [], []
    for u in FE_VOLTAGES:
        path = frequency_response(model, voltage=u, band_hz=band, harmonics=FE_HARMONICS, max_steps=max_steps)
        intervals = _unstable_intervals(path)
        top = int(np.nanargmax(path.peak_strain))
        rec = _summary(path) | {"voltage_v": u, "max_steps": max_steps, "stability": [bool(v) for v in path.stable],
                                "end_hz": float(path.frequency_hz[-1]), "end_mm": float(path.amplitude_m[-1] * 1e3),
                                "end_strain": float(path.peak_strain[-1]),
                                "max_strain_hz": float(path.frequency_hz[top]),
                                "max_strain_mm": float(path.amplitude_m[top] * 1e3),
                                "unstable": [{"from_hz": float(path.frequency_hz[i]),
                                              "to_hz": float(path.frequency_hz[j]),
                                              "from_mm": float(path.amplitude_m[i] * 1e3),
                                              "to_mm": float(path.amplitude_m[j] * 1e3),
                                              "from_strain": float(path.peak_strain[i]), "first": i, "last": j}
                                             for i, j in intervals]}
        rec.pop("unstable_points")
        runs.append(rec)
        paths.append((path, intervals))
    return {"elements": fe.mesh.n_elements, "dofs": model.n, "exact_f1_hz": f1, "band_hz": band,
            "section_law_max_strain": moment_peak_strain(ctx.system), "runs": runs}, paths


def _keys(res, asym, fe):
    k = {}
    for r in res:
        m = r["mode"]
        for tag, name in (("h1", "one mode, H = 1"), ("h5", "one mode, H = 5"), ("m4", "four modes, H = 5")):
            s = r["runs"][name]
            k[f"m{m}_{tag}_peak_hz"] = s["peak_hz"]
            k[f"m{m}_{tag}_peak_mm"] = s["peak_mm"]
            k[f"m{m}_{tag}_folds"] = len(s["fold_hz"])
            k[f"m{m}_{tag}_fold_hz"] = s["fold_hz"][0] if s["fold_hz"] else math.nan
        k[f"m{m}_band_lo"] = r["band_hz"][0]
        k[f"m{m}_left_band"] = float(all(s["status"] == "left_range" for s in r["runs"].values()))
        k[f"m{m}_h5_h3_um"] = r["runs"]["one mode, H = 5"]["peak_h3_mm"] * 1e3
        k[f"m{m}_h5_share"] = r["runs"]["one mode, H = 5"]["highest_share"]
    for j, row in enumerate(asym["rows"]):
        k[f"asym{j}_hz"] = row["frequency_hz"]
        k[f"asym{j}_h2_ratio"] = row["hb_m"][2] / row["hb_m"][1]
        k[f"asym{j}_h3_ratio"] = row["hb_m"][3] / row["hb_m"][1]
        k[f"asym{j}_diff"] = max(row["difference"][:4])
    k["shift_mm"] = asym["shift_m"] * 1e3
    k["section_max"] = fe["section_law_max_strain"]
    for r in fe["runs"]:
        v = int(r["voltage_v"])
        k[f"fe{v}_fold_hz"] = r["fold_hz"][0] if r["fold_hz"] else math.nan
        k[f"fe{v}_fold_mm"] = r["fold_mm"][0] if r["fold_mm"] else math.nan
        for j, iv in enumerate(r["unstable"][:MAX_INTERVALS]):
            for name in ("from_hz", "to_hz", "from_mm", "to_mm", "from_strain"):
                k[f"fe{v}_u{j}_{name}"] = iv[name]
        k[f"fe{v}_max_strain"] = r["max_peak_strain"]
        k[f"fe{v}_max_strain_hz"] = r["max_strain_hz"]
        k[f"fe{v}_max_strain_mm"] = r["max_strain_mm"]
        k[f"fe{v}_end_hz"] = r["end_hz"]
        k[f"fe{v}_end_mm"] = r["end_mm"]
        k[f"fe{v}_end_strain"] = r["end_strain"]
        k[f"fe{v}_points"] = r["points"]
        k[f"fe{v}_share_percent"] = 100 * r["highest_share"]
    return k


def _second(keys) -> str:
    """The second resonance: a peak in the band, or a branch that leaves it (softening runaway)."""
    lead = ("Near the second resonance the largest amplitudes in the band are {m2_h1_peak_mm:.4f}, "
            "{m2_h5_peak_mm:.4f} and {m2_m4_peak_mm:.4f} mm")
    if keys["m2_left_band"]:
        lead += (" at the band's lower end ({m2_band_lo:.3f} Hz): after the fold at {m2_h1_fold_hz:.3f}, "
                 "{m2_h5_fold_hz:.3f} and {m2_m4_fold_hz:.3f} Hz the softening branch turns back and "
                 "leaves the band, still growing.")
    else:
        lead += ", with a fold at {m2_h1_fold_hz:.3f}, {m2_h5_fold_hz:.3f} and {m2_m4_fold_hz:.3f} Hz."
    return lead


def _sentence(keys, fe) -> str:
    def fe_part(v):
        run = next(r for r in fe["runs"] if int(r["voltage_v"]) == v)
        text = (f"at {v} V the path climbs the resonant branch to a fold at {{fe{v}_fold_hz:.4f}} Hz "
                f"({{fe{v}_fold_mm:.3f}} mm)" if run["fold_hz"] else f"at {v} V the path has no fold")
        if run["unstable"]:
            parts = [f"from {{fe{v}_u{j}_from_hz:.4f}} Hz ({{fe{v}_u{j}_from_mm:.3f}} mm, peak strain "
                     f"{{fe{v}_u{j}_from_strain:.3g}}) to {{fe{v}_u{j}_to_hz:.4f}} Hz ({{fe{v}_u{j}_to_mm:.3f}} mm)"
                     for j in range(min(len(run["unstable"]), MAX_INTERVALS))]
            more = f" and {len(run['unstable']) - MAX_INTERVALS} more stretch(es)" \
                if len(run["unstable"]) > MAX_INTERVALS else ""
            text += f"; Hill's method finds it unstable {', '.join(parts)}{more}"
        else:
            text += "; every state is stable"
        text += (f"; its peak strain reaches {{fe{v}_max_strain:.3g}} at {{fe{v}_max_strain_hz:.4f}} Hz "
                 f"({{fe{v}_max_strain_mm:.3f}} mm), harmonic {FE_HARMONICS} carrying up to "
                 f"{{fe{v}_share_percent:.1f}} %")
        if run["status"] == "max_steps":
            ended = f"and it then creeps on in ever smaller steps (stopped after {{fe{v}_points}} points)"
        elif run["status"] == "left_range":
            ended = f"and the path turns back and leaves the band at its lower end after {{fe{v}_points}} points"
        elif run["status"] == "completed":
            ended = f"and the path reaches the band's upper end after {{fe{v}_points}} points"
        else:
            ended = f"and its continuation ends ({run['status'].replace('_', ' ')}) after {{fe{v}_points}} points"
        past = "past" if run["end_strain"] > fe["section_law_max_strain"] else "below"
        return text + f", {ended} at {{fe{v}_end_hz:.4f}} Hz, {{fe{v}_end_mm:.3f}} mm and peak strain " \
                      f"{{fe{v}_end_strain:.3g}} ({past} the section law's maximum)"

    return (
        "At {u0:g} V the first resonance of one mode peaks at {m1_h1_peak_mm:.3f} mm ({m1_h1_peak_hz:.4f} Hz) with "
        "H = 1 and at {m1_h5_peak_mm:.3f} mm ({m1_h5_peak_hz:.4f} Hz) with H = 5 (harmonic 3 there "
        "{m1_h5_h3_um:.2f} µm, largest share of harmonic 5 {m1_h5_share:.1e}): the single-harmonic balance is "
        "accurate here; four coupled modes lower the peak to {m1_m4_peak_mm:.3f} mm at {m1_m4_peak_hz:.4f} Hz.  "
        + _second(keys) + "  With the bottom patch shifted by {shift_mm:g} mm the balance gives "
        "2Ω/Ω = {asym0_h2_ratio:.3e} and 3Ω/Ω = {asym0_h3_ratio:.3e} at {asym0_hz:.3f} Hz, "
        "{asym1_h2_ratio:.3e} and {asym1_h3_ratio:.3e} at {asym1_hz:.3f} Hz; time integration from rest "
        "agrees on the mean, Ω, 2Ω and 3Ω to {asym0_diff:.1e} and {asym1_diff:.1e}.  "
        "The finite elements (paper mesh, H = 3), where the Newmark runs fail: " + fe_part(100) + "; "
        + fe_part(90) + ".  The patched section's moment–curvature law has its maximum at strain "
        "{section_max:.3g}; near and past it the strain localises in the elements and the law is an "
        "extrapolation, which is where time integration stops settling.")


def _figure(ctx, paths, asym, fe, fe_paths):
    fig, axes = new_figure(2, 2, width=10.0, height=7.4)
    for ax, (k, runs) in zip(axes[0], enumerate(paths)):
        for name, p in runs.items():
            p.plot(ax, label=name)
        if k == 0:
            for u, (p, _) in zip(FE_VOLTAGES, fe_paths):
                if u == VOLTAGE:
                    p.plot(ax, label=f"finite elements, H = {FE_HARMONICS}")
        ax.set_title(f"Resonance {k + 1} at {VOLTAGE:g} V", fontsize=9)
        ax.legend(fontsize=7)
    ax = axes[1, 0]
    width = 0.18
    for j, row in enumerate(asym["rows"]):
        order = np.arange(4)
        ax.bar(order + (2 * j - 1.5) * width, np.maximum(row["hb_m"], 1e-12), width,
               label=f"balance, {row['frequency_hz']:.3f} Hz")
        ax.bar(order + (2 * j - 0.5) * width, np.maximum(row["ti_m"], 1e-12), width, hatch="//", fill=False,
               label=f"time integration, {row['frequency_hz']:.3f} Hz")
    ax.set_yscale("log")
    ax.set_xticks(range(4), ["mean", "Ω", "2Ω", "3Ω"])
    ax.set_ylabel("harmonic at the point (m)")
    ax.set_title(f"Shifted layout ({asym['shift_m'] * 1e3:g} mm), {VOLTAGE:g} V", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    for u, (p, intervals) in zip(FE_VOLTAGES, fe_paths):
        ax.plot(p.frequency_hz, p.peak_strain, label=f"{u:g} V")
        for i, j in intervals:
            ax.plot(p.frequency_hz[i:j + 1], p.peak_strain[i:j + 1], "--", color="k", lw=0.8)
    ax.axhline(fe["section_law_max_strain"], color="C3", lw=0.8, label="maximum of the section law")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("peak ceramic strain")
    ax.set_title("Finite elements: peak strain along the path (dashed: unstable)", fontsize=9)
    ax.legend(fontsize=7)
    return fig


@step("steady_state", "Steady states by the multi-harmonic balance", paper="sections 4.3, 6, 7",
      theories=("linear",), rests_on="the geometrically linear finite elements and the single-mode equation (26)")
def steady_state(ctx) -> StepOutput:
    """Resonances at 100 V (H = 1 vs 5, one vs four modes), the asymmetric spectrum, the FE path."""
    res, paths = _resonances(ctx)
    asym = _asymmetric(ctx)
    fe, fe_paths = _finite_elements(ctx)
    keys = _keys(res, asym, fe) | {"u0": VOLTAGE}
    table = Table({"resonance": [r["mode"] for r in res for _ in r["runs"]],
                   "model": [name for r in res for name in r["runs"]],
                   "peak (Hz)": [s["peak_hz"] for r in res for s in r["runs"].values()],
                   "peak (mm)": [s["peak_mm"] for r in res for s in r["runs"].values()],
                   "unstable points": [s["unstable_points"] for r in res for s in r["runs"].values()]},
                  caption=f"Peaks of the continued responses at {VOLTAGE:g} V")
    data = {"resonances": res, "asymmetric": asym, "finite_elements": fe}
    return StepOutput(_sentence(keys, fe), keys, data, table, _figure(ctx, paths, asym, fe, fe_paths))
