"""Step 3: amplitude against voltage at the first natural frequency (Figs. 2-3).

The same Table 2 numbers read under both conventions, the paper-convention set converted
for the consistent model (SPEC.md: it must give the identical curve), and the linear
prediction.
"""

from __future__ import annotations

import numpy as np

from ..context import PAPER_LINEAR_EXCESS
from ..figures import new_figure, shade_past_section_peak
from ..registry import StepOutput, Table, step

LINES = {"paper": ("C0", "-"), "consistent": ("C1", "-"), "converted": ("k", ":")}


def _readings(ctx):
    return {"paper": ctx.paper_reading, "consistent": ctx.consistent_reading, "converted": ctx.converted}


def _branches(ax, voltage, states, color, ls, label):
    """Every branch of a SteadyStates (solid stable, dashed unstable), amplitude in mm."""
    amp = states.amplitude_at_point * 1e3
    for b in range(amp.shape[-1]):
        y = amp[:, b]
        if not np.isfinite(y).any():
            continue
        stable = np.where(states.stable[:, b], y, np.nan)
        unstable = np.where(~states.stable[:, b], y, np.nan)
        ax.plot(voltage, stable, ls, color=color, label=label if b == 0 else None)
        ax.plot(voltage, unstable, "--", color=color, lw=0.8)


def _lowest(states):
    """The smallest-amplitude steady state at each voltage (the branch reached from rest)."""
    return states.amplitude_at_point[:, 0], states.peak_strain[:, 0]


def _figure(ctx, voltage, results, linear, limit):
    fig, ax = new_figure()
    ax.plot(voltage, linear * 1e3, color="0.5", lw=1, label="linear prediction")
    for name, states in results.items():
        color, ls = LINES[name]
        label = {"converted": "converted set, consistent model"}.get(name, f"{name} convention")
        if name == ctx.system.convention:
            label += " (the system's)"
        _branches(ax, voltage, states, color, ls, label)
    top = max(max(np.nanmax(r.amplitude_at_point[:, 0]) for r in results.values()), float(np.min(limit))) * 1e3
    ax.set_ylim(0, 1.3 * top)
    ax.set_xlim(voltage[0], voltage[-1])
    shade_past_section_peak(ax, voltage, limit * 1e3)
    ax.set_xlabel("voltage amplitude U0 (V)")
    ax.set_ylabel(f"amplitude at x = {ctx.point * 1e3:.0f} mm (mm)")
    ax.set_title("Amplitude vs voltage at the first natural frequency")
    ax.legend(fontsize=8, loc="upper left")
    return fig


@step("voltage", "Amplitude vs voltage at the first natural frequency", paper="Figs. 2-3",
      theories=("linear", "stretching"), rests_on="the single-mode equation (26)")
def amplitude_vs_voltage(ctx) -> StepOutput:
    """Single-mode harmonic balance at Omega = omega_1 for U0 in the voltage range."""
    s = ctx.settings
    voltage = np.linspace(s.voltages[0], s.voltages[1], s.n_voltages)
    osc = ctx.oscillator(ctx.paper_reading, 0)
    omega = osc.natural_omega
    results = {name: ctx.steady_states(system, 0, omega=omega, voltage=voltage)
               for name, system in _readings(ctx).items()}
    linear = osc.linear_amplitude(omega=omega, voltage=voltage) * abs(ctx.shape_at_point(ctx.paper_reading, 0))
    limit = ctx.amplitude_limit(ctx.paper_reading, 0, voltage)
    per_m = ctx.strain_per_unit_p(ctx.paper_reading, 0) / abs(ctx.shape_at_point(ctx.paper_reading, 0))
    lows = {name: _lowest(r) for name, r in results.items()}
    a_paper, a_cons, a_conv = (lows[n][0] for n in ("paper", "consistent", "converted"))
    mismatch = float(np.nanmax(np.abs(a_conv - a_paper) / np.where(a_paper > 0, a_paper, np.inf)))
    keys = {
        "frequency": omega / (2 * np.pi), "u_max": float(voltage[-1]),
        "paper_excess_percent": PAPER_LINEAR_EXCESS,
        "a_paper_mm": a_paper[-1] * 1e3, "a_linear_mm": linear[-1] * 1e3,
        "linear_excess_percent": 100 * (linear[-1] / a_paper[-1] - 1),
        "a_consistent_mm": a_cons[-1] * 1e3, "converted_mismatch": mismatch,
        "strain_paper": lows["paper"][1][-1], "strain_linear": linear[-1] * per_m,
        "law_strain": float(ctx.section_peak_strain(ctx.paper_reading, voltage[-1])),
    }
    sentence = ("At Ω/2π = {frequency:.3f} Hz and U0 = {u_max:.0f} V the paper-convention model gives "
                "{a_paper_mm:.3g} mm where the linear model predicts {a_linear_mm:.3g} mm "
                "({linear_excess_percent:.0f} % more"
                + ("; the paper reports differences of up to {paper_excess_percent:.0f} % against an "
                   "imagined linear behaviour" if ctx.is_paper_setup else "")
                + "); the consistent reading of the same numbers gives {a_consistent_mm:.3g} mm, and "
                "the converted parameter set reproduces the paper-convention curve to a relative "
                "{converted_mismatch:.1e}.  Peak ceramic strain: {strain_paper:.2e} on the non-linear curve, "
                "{strain_linear:.2e} on the linear one; the patched section's moment-curvature law peaks at "
                "{law_strain:.2e} at that voltage (states beyond it are shaded: extrapolated).")
    columns = {"U0 (V)": voltage, "linear (m)": linear}
    data = {"voltage_V": voltage, "frequency_hz": omega / (2 * np.pi), "linear_m": linear,
            "amplitude_limit_m": limit, "section_peak_strain": ctx.section_peak_strain(ctx.paper_reading, voltage)}
    for name, r in results.items():
        columns[f"{name} (m)"] = lows[name][0]
        columns[f"{name} strain"] = lows[name][1]
        data[name] = {"amplitude_m": r.amplitude_at_point, "stable": r.stable, "peak_strain": r.peak_strain,
                      "past_section_peak": r.past_section_peak, "count": r.count}
    table = Table(columns, caption="Smallest steady-state amplitude at the measurement point")
    return StepOutput(sentence, keys, data, table, _figure(ctx, voltage, results, linear, limit))
