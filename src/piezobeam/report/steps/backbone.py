"""Step 4: the second-resonance backbone (Fig. 4): resonance peak against voltage near mode 2.

The peak of the frequency response connected to the weakly excited, linear resonance is
the smallest top (zero discriminant, :mod:`piezobeam.hb.frf`) of the response curve; under
the paper's convention the curve also has far-reaching upper branches (their amplitudes
put the ceramic well beyond the weak-field range) that a sweep starting from rest does not
reach, so a plain "largest amplitude in a band" would pick those instead.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..figures import new_figure, shade_extrapolated
from ..registry import StepOutput, Table, step

BAND = (0.9, 1.02)  # Omega / omega_2 searched for the peak


def resonance_peak(osc, voltage):
    """(A, Omega) of the resonance peak connected to the linear one, units of p and rad/s."""
    from ...hb.frf import peak_amplitudes, response_curve

    w0 = osc.natural_frequency
    linear = float(osc.linear_amplitude(w0, voltage))
    if linear == 0:
        return 0.0, w0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        peaks = np.sort(peak_amplitudes(osc, voltage, ((1e-3 * linear) ** 2, (10 * linear) ** 2)))
        for a in peaks:
            omega, _ = response_curve(osc, voltage, [a * (1 - 1e-9)])
            w = float(np.nanmean(omega)) if np.isfinite(omega).any() else np.nan
            if BAND[0] * w0 <= w <= BAND[1] * w0:
                return float(a), w
    return np.nan, np.nan


def _comparison(keys) -> str:
    """How the computed backbone compares with the paper's Fig. 4 (softening, saturating)."""
    softening = keys["shift_percent"] < 0
    saturating = keys["growth"] < keys["voltage_ratio"]
    if softening and saturating:
        return ": the saturating, softening peak of the paper's Fig. 4"
    return (", unlike the paper's Fig. 4 (" + ("softening" if softening else "not softening") + ", "
            + ("saturating" if saturating else "not saturating") + ")")


def _figure(ctx, voltage, peak_mm, peak_hz, linear_mm, free_hz, free_mm, limit_mm, f2):
    fig, (ax_u, ax_f) = new_figure(1, 2, width=9.5, height=4.0)
    ax_u.plot(voltage, peak_mm, "o-", ms=3, label="resonance peak (HB)")
    ax_u.plot(voltage, linear_mm, color="0.5", lw=1, label="linear prediction")
    ax_u.set_ylim(0, 1.3 * max(np.nanmax(peak_mm), limit_mm))
    ax_u.set_xlabel("voltage amplitude U0 (V)")
    ax_u.set_ylabel(f"peak amplitude at x = {ctx.point * 1e3:.0f} mm (mm)")
    shade_extrapolated(ax_u, limit_mm, ctx.settings.weak_field_strain)
    ax_u.legend(fontsize=8, loc="upper left")
    ax_f.plot(free_hz, free_mm, "--", color="0.4", label="free undamped backbone")
    ax_f.plot(peak_hz, peak_mm, "o-", ms=3, label="resonance peak")
    ax_f.axvline(f2, color="k", lw=0.6, ls=":")
    ax_f.set_ylim(0, 1.3 * max(np.nanmax(peak_mm), limit_mm))
    ax_f.set_xlabel("resonance frequency (Hz)")
    ax_f.set_ylabel("peak amplitude (mm)")
    shade_extrapolated(ax_f, limit_mm, ctx.settings.weak_field_strain)
    ax_f.legend(fontsize=8, loc="upper left")
    fig.suptitle(f"Second resonance: peak amplitude and frequency ({ctx.system.convention} convention)",
                 fontsize=10)
    return fig


@step("backbone", "Second-resonance backbone", paper="Fig. 4")
def second_resonance_backbone(ctx) -> StepOutput:
    """Peak amplitude and its frequency against voltage near the second natural frequency."""
    from ...hb import free_backbone

    s = ctx.settings
    system = ctx.system
    osc = ctx.oscillator(system, 1)
    phi = abs(ctx.shape_at_point(system, 1))
    voltage = np.linspace(*s.voltages, s.backbone_voltages)
    peaks = np.array([resonance_peak(osc, u) for u in voltage])
    amp, omega = peaks[:, 0], peaks[:, 1]
    strain = amp * ctx.strain_per_unit_p(system, 1)
    w2 = osc.natural_frequency
    linear = osc.linear_amplitude(w2, voltage) * phi
    free_a = np.linspace(0.0, 1.1 * np.nanmax(amp), 100)
    free_w = free_backbone(osc, free_a)
    limit = ctx.amplitude_limit(system, 1)
    keys = {"f2": w2 / (2 * np.pi), "u_max": float(voltage[-1]), "peak_mm": amp[-1] * phi * 1e3,
            "linear_mm": linear[-1] * 1e3, "peak_hz": omega[-1] / (2 * np.pi),
            "shift_percent": 100 * (omega[-1] / w2 - 1), "strain": strain[-1],
            "growth": amp[-1] / amp[1], "voltage_ratio": voltage[-1] / voltage[1], "u_low": float(voltage[1])}
    sentence = ("Near the second natural frequency ({f2:.2f} Hz) the resonance peak softens: at {u_max:.0f} V "
                "it lies at {peak_hz:.2f} Hz ({shift_percent:+.2f} %) with {peak_mm:.3g} mm, against "
                "{linear_mm:.3g} mm for the linear model; from {u_low:.3g} V to {u_max:.0f} V the peak grows "
                "{growth:.3g}-fold while the voltage grows {voltage_ratio:.3g}-fold" + _comparison(keys) + ".  "
                "Peak ceramic strain at {u_max:.0f} V: {strain:.2e}.")
    table = Table({"U0 (V)": voltage, "peak amplitude (m)": amp * phi, "peak frequency (Hz)": omega / (2 * np.pi),
                   "linear (m)": linear, "peak strain": strain})
    data = {"voltage_V": voltage, "peak_amplitude_m": amp * phi, "peak_frequency_hz": omega / (2 * np.pi),
            "linear_m": linear, "peak_strain": strain, "free_backbone_amplitude_m": free_a * phi,
            "free_backbone_frequency_hz": free_w / (2 * np.pi), "natural_frequency_hz": w2 / (2 * np.pi),
            "amplitude_limit_m": limit}
    fig = _figure(ctx, voltage, amp * phi * 1e3, omega / (2 * np.pi), linear * 1e3, free_w / (2 * np.pi),
                  free_a * phi * 1e3, limit * 1e3, w2 / (2 * np.pi))
    return StepOutput(sentence, keys, data, table, fig)
