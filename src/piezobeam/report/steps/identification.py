"""Step 8: identification round trip on synthetic measurements (section 5).

Synthetic versions of the paper's two measurements -- amplitude against voltage at the
first natural frequency (Fig. 3) and the second-resonance backbone (Fig. 4) -- and a
frequency sweep through the first resonance (which fixes the sign of E_c^(2)) are made
from the system with a known noise level, written to and read back from the measurement
CSV format, and fitted from a perturbed start.  A second fit of all four non-linear
parameters reports which of them such data can determine (section 7: E_c^(1) and d31^(1)
only through their product).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from ..figures import new_figure, shade_past_section_peak
from ..registry import StepOutput, Table, step

FITTED = ("youngs_modulus_2", "d31_2")
ALL = ("youngs_modulus_1", "youngs_modulus_2", "d31_1", "d31_2")
START_FACTORS = {"youngs_modulus_2": 0.5, "d31_2": 1.5}
LABELS = {"youngs_modulus_1": "E_c^(1)", "youngs_modulus_2": "E_c^(2)", "d31_1": "d31^(1)", "d31_2": "d31^(2)"}


def _measurements(ctx, truth, material):
    """The three synthetic curves, after a round trip through the measurement CSV format."""
    from ...identify import read_csv, synthesize, write_csv

    s = ctx.settings
    voltages = np.linspace(0.05 * s.voltages[1], s.voltages[1], s.identify_points)
    modal = ctx.modes(truth)
    f1 = modal.frequencies_hz[0]
    # At f1 itself eps1 enters the balance only squared; a sweep through the resonance
    # fixes its sign (softening or hardening).
    sweep_f = np.linspace(0.99 * f1, 1.01 * f1, s.identify_points)
    curves = [synthesize(truth, voltages, noise=s.identify_noise, seed=1, label="amplitude at f1", modal=modal,
                         material=material),
              synthesize(truth, 0.2 * s.voltages[1], frequency_hz=sweep_f, kind="sweep", noise=s.identify_noise, seed=3,
                         label="sweep through the first resonance", modal=modal, material=material)]
    if ctx.is_driven(truth, 1):  # a layout that does not drive mode 2 has no second-resonance backbone
        curves.insert(1, synthesize(truth, voltages, kind="backbone", mode=2, noise=s.identify_noise, seed=2,
                                    label="second-resonance backbone", modal=modal, material=material))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "measurements.csv"
        write_csv(path, curves)
        return read_csv(path), path.name


def _fits(ctx, truth, curves, material):
    from ...identify import fit

    start = {n: START_FACTORS[n] * getattr(material, n) for n in FITTED}
    modal = ctx.modes(truth)
    return (fit(truth, curves, FITTED, material=material.name, start=start, modal=modal),
            fit(truth, curves, ALL, material=material.name, start=start, modal=modal))


def ceramic_volumes(system) -> dict:
    """Volume of ceramic (m^3) of each piezoelectric material the patches use."""
    out: dict[str, float] = {}
    for p in system.patches:
        mat = system.material(p.material)
        if not mat.is_piezoelectric:
            continue
        width = system.beam.width if p.width is None else p.width
        out[mat.name] = out.get(mat.name, 0.0) + p.length * p.thickness * width * len(p.layer_faces())
    return out


def fitted_material(system):
    """(material identified, its share of the ceramic volume, the other materials): the
    material that makes up most of the ceramic; None if there is none."""
    volumes = ceramic_volumes(system)
    if not volumes:
        return None, 0.0, ()
    name = max(volumes, key=volumes.get)
    return system.material(name), volumes[name] / sum(volumes.values()), tuple(n for n in volumes if n != name)


def _literal(text: str) -> str:
    """``text`` safe inside a sentence template (braces doubled)."""
    return text.replace("{", "{{").replace("}", "}}")


def _nothing_to_identify(ctx) -> StepOutput:
    fig, ax = new_figure(width=6.0, height=2.0)
    ax.axis("off")
    ax.text(0.5, 0.5, "no piezoelectric patch: nothing to identify", ha="center", va="center")
    return StepOutput("The system has no patch of piezoelectric material, so there is no non-linear "
                      "material law to identify; the step is skipped.", {}, {"skipped": True}, Table({}), fig)


def _figure(ctx, result, analysis, curves):
    fig, axes = new_figure(1, 4, width=16.0, height=3.9)
    for ax, curve in zip(axes[:3], curves):
        val = result.validate(curve)
        abscissa, xlabel = curve.abscissa
        ax.plot(abscissa, curve.amplitude * 1e3, "o", ms=3, color="k", label="synthetic data")
        model = np.asarray(val.model_amplitude, float)
        model = model if model.ndim == 2 else model[:, None]
        for b in range(model.shape[1]):
            ax.plot(val.model_abscissa, model[:, b] * 1e3, color="C0", lw=1,
                    label="fitted model" if b == 0 else None)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("amplitude (mm)")
        ax.set_title(curve.label or curve.kind, fontsize=9)
        ax.set_ylim(0, 1.3 * np.nanmax(curve.amplitude) * 1e3)
        order = np.argsort(abscissa)
        limit = ctx.amplitude_limit(result.system, (curve.mode or 1) - 1, np.asarray(curve.voltage)[order])
        shade_past_section_peak(ax, np.asarray(abscissa)[order], limit * 1e3)
        ax.legend(fontsize=7, loc="lower right")
    sv = np.asarray(analysis.singular_values, float)
    tol = analysis.rank_tolerance * sv.max()
    colors = ["C2" if c.determined else "C3" for c in analysis.combinations]
    axes[3].bar(np.arange(1, sv.size + 1), np.maximum(sv, 1e-3 * tol), color=colors)
    axes[3].axhline(tol, color="k", ls="--", lw=0.8, label="rank tolerance")
    axes[3].set_yscale("log")
    axes[3].set_xlabel("direction in parameter space (green: determined)")
    axes[3].set_ylabel("singular value of the scaled Jacobian")
    axes[3].set_title("identifiability of E_c^(1), E_c^(2), d31^(1), d31^(2)", fontsize=9)
    axes[3].legend(fontsize=7)
    return fig


def _strain(ctx, system, mode, amplitude_m):
    """Peak ceramic strain of single-mode steady states with the given amplitudes at the point."""
    k = (mode or 1) - 1
    return np.asarray(amplitude_m) / abs(ctx.shape_at_point(system, k)) * ctx.strain_per_unit_p(system, k)


def _keys(result, analysis, material, noise):
    keys = {"noise_percent": 100 * noise, "n_points": int(sum(len(c) for c in result.curves)),
            "rms_percent": 100 * float(np.sqrt(np.mean(result.residuals**2))),
            "rank": analysis.rank, "n_parameters": len(ALL)}
    for name, tag in (("youngs_modulus_2", "e2"), ("d31_2", "d2")):
        est = result.parameters[name]
        true = getattr(material, name)
        keys[f"{tag}_error_percent"] = 100 * (est.value / true - 1)
        keys[f"{tag}_stderr_percent"] = (100 * abs(est.stderr / true) if est.stderr is not None
                                         else float("nan"))
        keys[f"{tag}_start_percent"] = 100 * (START_FACTORS[name] - 1)
    return keys


@step("identification", "Identification round trip", paper="section 5, Table 2",
      theories=("linear", "stretching"), rests_on="the single-mode coefficients of eq. (26)")
def identification(ctx) -> StepOutput:
    """Fit E_c^(2), d31^(2) to synthetic Fig. 3/Fig. 4 data; identifiability of all four."""
    truth = ctx.system
    material, share, others = fitted_material(truth)
    if material is None:
        return _nothing_to_identify(ctx)
    curves, csv_name = _measurements(ctx, truth, material.name)
    result, analysis = _fits(ctx, truth, curves, material)
    keys = _keys(result, analysis, material, ctx.settings.identify_noise)
    missing = ", ".join(LABELS[n] for n in analysis.not_identifiable) or "none"
    symmetric = ctx.oscillator(truth, 0).q == 0 and ctx.oscillator(truth, 0).h == 0
    if {"youngs_modulus_1", "d31_1"} <= set(analysis.not_identifiable) and symmetric:
        missing += " (the paper's section 7: the symmetric set-up cannot separate E_c^(1) from d31^(1))"
    chosen = ""
    if others:
        keys["material_share_percent"] = 100 * share
        name = _literal(repr(material.name))
        rest = _literal(", ".join(repr(o) for o in others))
        chosen = (f"The system has {len(others) + 1} piezoelectric materials; the step identifies "
                  f"{name}, which makes up {{material_share_percent:.0f}} % of the ceramic volume, "
                  f"with {rest} held at {'its' if len(others) == 1 else 'their'} values.  ")
    which = _literal(", ".join(c.label for c in result.curves))
    sentence = chosen + ("From {n_points} synthetic points (" + which + "; {noise_percent:g} % noise, read back "
                "from the "
                "measurement CSV format) and a start {e2_start_percent:+.0f} % / {d2_start_percent:+.0f} % off, "
                "the fit recovers E_c^(2) within {e2_error_percent:+.2f} % (standard error "
                "{e2_stderr_percent:.2g} %) and d31^(2) within {d2_error_percent:+.2f} % ({d2_stderr_percent:.2g} %), "
                "residual {rms_percent:.2g} % rms.  Fitting all four non-linear parameters, the data determine "
                "{rank} of {n_parameters} directions; not identifiable individually: " + missing + ".")
    rows = [(c.label, float(v), float(a), float(p)) for c, pred in zip(result.curves, result.predictions)
            for v, a, p in zip(c.voltage, c.amplitude, pred)]
    table = Table({"curve": [r[0] for r in rows], "U0 (V)": [r[1] for r in rows],
                   "measured (m)": [r[2] for r in rows], "fitted model (m)": [r[3] for r in rows]})
    data = {"fit": result.to_dict(), "identifiability": analysis.to_dict(), "measurement_file": csv_name,
            "truth": {n: getattr(material, n) for n in ALL},
            "start": {n: START_FACTORS[n] * getattr(material, n) for n in FITTED},
            "curves": [{"label": c.label, "kind": c.kind, "mode": c.mode, "voltage_V": c.voltage,
                        "frequency_hz": c.frequency_hz, "amplitude_m": c.amplitude,
                        "peak_strain": _strain(ctx, truth, c.mode, c.amplitude)} for c in result.curves]}
    return StepOutput(sentence, keys, data, table, _figure(ctx, result, analysis, result.curves))
