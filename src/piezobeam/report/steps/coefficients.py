"""Step 2: the single-mode coefficients of eq. (26) for modes 1 and 2, both conventions."""

from __future__ import annotations

import numpy as np

from ..figures import EXTRAPOLATED_COLOR, PAST_PEAK_LABEL, new_figure
from ..registry import StepOutput, Table, step

NAMES = ("m", "d", "c", "eps1", "f", "g", "q", "h")
CONVENTIONS = ("paper", "consistent")


def _coefficients(ctx):
    """{(convention, mode): SingleModeOscillator} for modes 1, 2 under both readings."""
    systems = {"paper": ctx.paper_reading, "consistent": ctx.consistent_reading}
    return {(name, k): ctx.oscillator(systems[name], k) for name in CONVENTIONS for k in (0, 1)}


def _effective(osc, amplitude_p):
    """Describing-function stiffness and coupling of eq. (26) relative to the linear ones.

    K_eff / c = 1 + 3/4 eps1 A^2 / c and P / F = 1 + 3/4 g A^2 / f (module hb.balance).
    """
    from ...hb.balance import amplitude_terms

    P, _, kappa = amplitude_terms(osc, amplitude_p**2)
    return kappa / osc.c, P / osc.f


def _figure(ctx, oscs):
    """Effective stiffness and coupling against the peak ceramic strain (modes share the axis)."""
    fig, (ax_k, ax_f) = new_figure(1, 2, width=9.0, height=3.8)
    law = float(ctx.section_peak_strain(ctx.system, 0.0))
    strain = np.linspace(0.0, 2.0 * law if np.isfinite(law) else 3.0 * ctx.settings.weak_field_strain, 200)
    for k, color in ((0, "C0"), (1, "C3")):
        amplitude_p = strain / ctx.strain_per_unit_p(ctx.paper_reading, k)
        for name, ls in (("paper", "-"), ("consistent", "--")):
            stiff, coupling = _effective(oscs[(name, k)], amplitude_p)
            ax_k.plot(strain * 1e6, stiff, ls, color=color, label=f"mode {k + 1}, {name}")
            ax_f.plot(strain * 1e6, coupling, ls, color=color, label=f"mode {k + 1}, {name}")
    for ax in (ax_k, ax_f):
        ax.set_xlabel("peak ceramic strain of the single-mode motion (µm/m)")
        ax.axhline(1.0, color="k", lw=0.6)
        ax.set_xlim(0, strain[-1] * 1e6)
        if np.isfinite(law):  # at U = 0: the section law's maximum in strain
            ax.axvspan(law * 1e6, strain[-1] * 1e6, color=EXTRAPOLATED_COLOR, alpha=0.5, lw=0, zorder=0,
                       label=PAST_PEAK_LABEL + " at U = 0")
    ax_k.set_ylabel("effective stiffness (c + ¾ε1A²) / c")
    ax_f.set_ylabel("effective coupling (f + ¾gA²) / f")
    ax_f.legend(fontsize=7)
    return fig


@step("coefficients", "Single-mode coefficients", paper="eqs. (26)-(28)",
      theories=("linear", "stretching"), rests_on="the single-mode equation (26)")
def single_mode_coefficients(ctx) -> StepOutput:
    """m, d, c, eps1, f, g (and q, h) of modes 1 and 2 under both conventions."""
    oscs = _coefficients(ctx)
    columns = {"coefficient": list(NAMES)}
    data = {}
    for (name, k), osc in oscs.items():
        values = [getattr(osc, n) for n in NAMES]
        columns[f"mode {k + 1} {name}"] = values
        data[f"mode{k + 1}_{name}"] = dict(zip(NAMES, values))
    p1, c1 = oscs[("paper", 0)], oscs[("consistent", 0)]
    keys = {
        "eps1_ratio": c1.eps1 / p1.eps1,
        "g_ratio": c1.g / p1.g,
        "omega1": p1.natural_frequency_hz,
        "omega2": oscs[("paper", 1)].natural_frequency_hz,
        "eps1_mode1_paper": p1.eps1,
        "g_mode1_paper": p1.g,
        "f_mode1": p1.f,
    }
    trend = {True: "shrinks", False: "grows"}
    sentence = ("With mass-normalised shapes m = 1 and c = ω_k² (√c/2π = {omega1:.3f} and {omega2:.2f} Hz); "
                "the consistent derivation gives ε1 = {eps1_ratio:.3g} times and g = {g_ratio:.3g} times the "
                "values of the paper's printed eq. (27) (mode 1: ε1 = {eps1_mode1_paper:.4g}, "
                "g = {g_mode1_paper:.4g}, f = {f_mode1:.4g} in SI units of p), so that with these parameters "
                f"the coupling f + ¾gA² {trend[p1.g / p1.f < 0]} with amplitude under the paper's convention "
                f"and {trend[c1.g / c1.f < 0]} under the consistent one (right panel).")
    table = Table(columns, caption="Coefficients of eq. (26), SI units of the modal coordinate p")
    return StepOutput(sentence, keys, data, table, _figure(ctx, oscs), show_table=True)
