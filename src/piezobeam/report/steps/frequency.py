"""Step 6: frequency responses with jumps: every HB branch with its stability, and slow
time-integration sweeps up and down of the same single-mode model (section 4.3)."""

from __future__ import annotations

import numpy as np

from ..figures import new_figure, shade_extrapolated
from ..registry import StepOutput, Table, step


def _hb(ctx, system, mode, voltage, band):
    from ...hb import frequency_response

    w0 = ctx.oscillator(system, mode).natural_frequency
    return frequency_response(ctx.oscillator(system, mode), voltage, (band[0] * w0, band[1] * w0),
                              points=ctx.settings.n_frequencies, shape_at_point=ctx.shape_at_point(system, mode),
                              strain_per_unit_p=ctx.strain_per_unit_p(system, mode),
                              strain_limit=ctx.settings.weak_field_strain)


def _sweep(ctx, system, mode, voltage, band):
    from ...integrate import sweep

    w0 = ctx.oscillator(system, mode).natural_frequency / (2 * np.pi)
    rom = ctx.rom(system, modes=(mode,))
    periods = ctx.settings.sweep_periods
    return sweep(rom, ctx.point, voltage, band[0] * w0, band[1] * w0, periods=periods,
                 steps_per_period=ctx.settings.steps_per_period)


def _draw_case(ax, ctx, mode, fr, sw, limit):
    s = abs(fr.states.shape_at_point)
    A = fr.curve_amplitude * s * 1e3
    for side in (0, 1):
        f = fr.curve_omega[side] / (2 * np.pi)
        ax.plot(f, np.where(fr.curve_stable[side], A, np.nan), "-", color="C0",
                label="HB stable" if side == 0 else None)
        ax.plot(f, np.where(~fr.curve_stable[side], A, np.nan), "--", color="C0", lw=0.9,
                label="HB unstable" if side == 0 else None)
    ax.plot(sw.up.frequency_hz, sw.up.amplitude_m * 1e3, color="C2", lw=0.9, label="time integration, sweep up")
    ax.plot(sw.down.frequency_hz, sw.down.amplitude_m * 1e3, color="C3", lw=0.9,
            label="time integration, sweep down")
    for j in fr.jumps:
        ax.annotate("", xy=(j.frequency_hz, s * j.to_amplitude * 1e3),
                    xytext=(j.frequency_hz, s * j.from_amplitude * 1e3),
                    arrowprops=dict(arrowstyle="->", color="k", lw=0.8))
    top = np.nanmax(np.concatenate([sw.up.amplitude_m, sw.down.amplitude_m])) * 1e3
    ax.set_xlim(fr.frequency_hz[0], fr.frequency_hz[-1])
    ax.set_ylim(0, 1.25 * max(top, np.nanmax(np.where(np.isfinite(fr.curve_omega[0]), A, np.nan))))
    shade_extrapolated(ax, limit * 1e3, ctx.settings.weak_field_strain)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel(f"amplitude at x = {ctx.point * 1e3:.0f} mm (mm)")
    ax.set_title(f"mode {mode + 1} near resonance, U0 = {fr.voltage:g} V", fontsize=9)


def _jump_summary(fr, sw):
    """HB jump frequencies for each sweep direction and the sweeps' largest jumps, Hz."""
    hb = {d: [j.frequency_hz for j in fr.jumps if j.sweep == d] for d in ("up", "down")}
    ti = {"up": sw.up.jump()[0], "down": sw.down.jump()[0]}
    return hb, ti


def _case_data(fr, sw):
    """Numbers of one case; sweep strains from the fundamental amplitude (single mode)."""
    s = abs(fr.states.shape_at_point)
    per_m = abs(fr.states.strain_per_unit_p) / s
    return {"voltage_V": fr.voltage, "frequency_hz": fr.frequency_hz, "hb_amplitude_m": fr.amplitude,
            "hb_stable": fr.states.stable, "hb_peak_strain": fr.peak_strain,
            "curve_amplitude_m": fr.curve_amplitude * s, "curve_frequency_hz": fr.curve_omega / (2 * np.pi),
            "curve_stable": fr.curve_stable,
            "jumps": [{"frequency_hz": j.frequency_hz, "from_m": s * j.from_amplitude, "to_m": s * j.to_amplitude,
                       "direction": j.direction, "sweep": j.sweep} for j in fr.jumps],
            "sweep_up": {"frequency_hz": sw.up.frequency_hz, "amplitude_m": sw.up.amplitude_m,
                         "peak_strain": per_m * sw.up.amplitude_m, "success": sw.up.success},
            "sweep_down": {"frequency_hz": sw.down.frequency_hz, "amplitude_m": sw.down.amplitude_m,
                           "peak_strain": per_m * sw.down.amplitude_m, "success": sw.down.success},
            "sweep_rate_hz_per_s": sw.rate_hz_per_s}


@step("frequency", "Frequency responses with jumps", paper="section 4.3")
def frequency_responses(ctx) -> StepOutput:
    """HB branches and time-integration sweeps near modes 1 and 2 (the system's convention)."""
    system = ctx.system
    cases = ctx.settings.sweep_cases
    fig, axes = new_figure(1, len(cases), width=5.0 * len(cases), height=4.2)
    axes = np.atleast_1d(axes)
    data, keys, columns = {}, {}, {}
    for n, ((mode, voltage, band), ax) in enumerate(zip(cases, axes), start=1):
        fr = _hb(ctx, system, mode, voltage, band)
        sw = _sweep(ctx, system, mode, voltage, band)
        _draw_case(ax, ctx, mode, fr, sw, ctx.amplitude_limit(system, mode))
        hb, ti = _jump_summary(fr, sw)
        data[f"mode{mode + 1}"] = _case_data(fr, sw)
        keys[f"u{n}"] = voltage
        keys[f"hb_up{n}"] = hb["up"][-1] if hb["up"] else float("nan")
        keys[f"hb_down{n}"] = hb["down"][0] if hb["down"] else float("nan")
        keys[f"ti_up{n}"], keys[f"ti_down{n}"] = ti["up"], ti["down"]
        keys[f"max_strain{n}"] = float(np.nanmax(fr.peak_strain))
        columns[f"mode {mode + 1} f (Hz)"] = fr.frequency_hz
        for b in range(3):
            columns[f"mode {mode + 1} branch {b + 1} (m)"] = fr.amplitude[:, b]
    axes[0].legend(fontsize=7, loc="upper left")
    sentence = ("Near the first resonance at {u1:g} V the HB response folds, with jumps at {hb_up1:.4g} Hz "
                "(sweep up) and {hb_down1:.4g} Hz (sweep down); the time-integration sweeps jump at "
                "{ti_up1:.4g} and {ti_down1:.4g} Hz.  Near the second resonance at {u2:g} V the HB jumps lie at "
                "{hb_up2:.4g} and {hb_down2:.4g} Hz and the sweeps jump at {ti_up2:.4g} and {ti_down2:.4g} Hz, "
                "the jump phenomenon of the paper's Fig. 6 (measured there on a PIC 181 rod).  Largest peak "
                "ceramic strain on the HB branches: {max_strain1:.2e} and {max_strain2:.2e}.")
    table = Table(columns, caption="HB steady states (three smallest branches) at the measurement point")
    return StepOutput(sentence, keys, data, table, fig)
