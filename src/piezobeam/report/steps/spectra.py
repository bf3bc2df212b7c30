"""Step 7: spectra of a symmetric and an asymmetric layout (section 7).

With one patch on each face at the same place, the E_c^(1) and gamma_1 terms of the two
layers cancel and eq. (26) has no quadratic terms: the response holds odd harmonics only.
Shifting the bottom patch along the beam breaks the cancellation, and even harmonics
(2 Omega first) appear, as in the paper's experiments with intentionally shifted patches.

Table 2's E_c^(1) and d31^(1) are determined only through their product (in gamma_2); on
their own they are unphysical (d31^(1) = -36.97 m/V would change d31 by ten million times
d31^(0) per unit strain), and in a shifted layout their gamma_1 = E0 d1 + E1 d0 makes the
parametric term h U0 exceed the linear stiffness c.  The asymmetric variant therefore uses a
split of the same product (every symmetric result is unchanged) with the first- and
second-order terms of eq. (7) equal at the weak-field strain: |d1| = |d2| S_weak.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..figures import new_figure
from ..registry import StepOutput, Table, step

TOL = 1e-8  # settling tolerance of the time integration (relative change of the fundamental)
FLOOR = 10 * TOL  # harmonics below this fraction of the fundamental are numerically zero
CONTRAST = 100.0  # 2 Omega of the shifted layout this many times the symmetric one: "much higher"


def shifted_layout(system, shift: float):
    """``system`` with each two-faced patch split and its bottom layer moved by ``shift`` (m)."""
    patches = []
    for p in system.patches:
        if p.faces != "both":
            patches.append(p)
            continue
        patches.append(replace(p, faces="top"))
        start = min(max(p.start + shift, 0.0), system.beam.length - p.length)
        patches.append(replace(p, faces="bottom", start=start))
    return replace(system, patches=tuple(patches))


def resplit(material, strain):
    """``material`` with (E1, d1) re-split, E1 d1 kept, so that |d1| strain = |d2| strain^2."""
    if material.d31_1 == 0 or material.d31_2 == 0:
        return material
    d1 = np.copysign(abs(material.d31_2) * strain, material.d31_1)
    return replace(material, d31_1=float(d1),
                   youngs_modulus_1=material.youngs_modulus_1 * material.d31_1 / float(d1))


def asymmetric_variant(system, shift: float, strain: float):
    """The shifted layout with the plausible (E1, d1) split of :func:`resplit`."""
    active = {p.material for p in system.patches}
    shifted = shifted_layout(system, shift)
    return shifted.with_materials(*(resplit(m, strain) for m in system.materials if m.name in active))


def _spectrum(ctx, system):
    from ...integrate import simulate

    rom = ctx.rom(system, modes=tuple(range(ctx.settings.spectrum_modes)))
    f1 = ctx.modes(system).omega[0] / (2 * np.pi)
    return simulate(rom, ctx.point, f1, ctx.settings.spectrum_voltage, harmonics=6, tol=TOL)


def _figure(ctx, results, shift):
    fig, axes = new_figure(1, 2, width=9.5, height=3.9, sharey=True)
    for ax, (name, sim) in zip(axes, results.items()):
        h = np.asarray(sim.harmonics)[1:]
        rel = np.maximum(h / h[0], FLOOR)
        order = np.arange(1, len(h) + 1)
        ax.vlines(order, FLOOR, rel, color="C0" if name == "symmetric" else "C3", lw=3)
        ax.plot(order, rel, "o", color="k", ms=3)
        ax.set_yscale("log")
        ax.set_ylim(FLOOR / 3, 3)
        ax.axhspan(FLOOR / 3, FLOOR, color="0.9", lw=0)
        ax.set_xticks(order, [f"{k}Ω" for k in order])
        ax.set_xlabel("harmonic of the excitation frequency")
        title = "symmetric layout" if name == "symmetric" else f"bottom patch shifted {shift * 1e3:g} mm"
        strain = float(sim.peak_strain)
        note = " (extrapolated)" if strain > ctx.settings.weak_field_strain else ""
        ax.set_title(f"{title}: f = {float(sim.frequency_hz):.3f} Hz", fontsize=9)
        ax.text(0.98, 0.97, f"peak ceramic strain {strain:.2e}{note}", transform=ax.transAxes, ha="right",
                va="top", fontsize=8, color="#b03030" if note else "k")
    axes[0].set_ylabel("harmonic amplitude / fundamental")
    fig.suptitle(f"Spectra of w at x = {ctx.point * 1e3:.0f} mm, U0 = {ctx.settings.spectrum_voltage:g} V "
                 f"(grey: below {FLOOR:.0e}, numerically zero)", fontsize=10)
    return fig


def _sentence(keys) -> str:
    """What the spectra show, phrased from the numbers (odd-only vs. even harmonics)."""
    sym_clean = keys["h2_sym"] < FLOOR
    contrast = keys["h2_asym"] > CONTRAST * max(keys["h2_sym"], FLOOR)
    return ("Driven at its first resonance with {u0:g} V, the symmetric set-up has a 2Ω component of {h2_sym:.1e} "
            "of the fundamental" + (", zero within the integration tolerance" if sym_clean else "")
            + " (3Ω: {h3_sym:.1e}), while shifting the bottom patch by {shift_mm:g} mm gives 2Ω = {h2_asym:.2e} "
            "(3Ω: {h3_asym:.1e})" + (": the even superharmonics the paper observed with shifted patches.  "
                                     if contrast else ", less contrast than the paper observed.  ")
            + "The system's own split of E_c^(1)·d31^(1) (Table 2's for the paper's set-up) would make the shifted layout's parametric term |h|U0 "
            "{table2_ratio:.3g} times the linear stiffness c, so the variant uses d31^(1) = {d1:.3g} m/V and "
            "E_c^(1) = {e1:.3g} Pa (same product, symmetric results unchanged).  Peak ceramic strain: "
            "{strain_sym:.2e} and {strain_asym:.2e}.")


@step("spectra", "Spectra of symmetric and asymmetric layouts", paper="section 7")
def spectra(ctx) -> StepOutput:
    """Time-integrated steady-state spectra at the first resonance, both layouts."""
    shift = ctx.settings.patch_shift
    strain = ctx.settings.weak_field_strain
    systems = {"symmetric": ctx.system, "asymmetric": asymmetric_variant(ctx.system, shift, strain)}
    table2 = ctx.oscillator(shifted_layout(ctx.system, shift), 0)
    mat = next(m for m in systems["asymmetric"].materials if m.name == ctx.system.patches[0].material)
    results = {name: _spectrum(ctx, s) for name, s in systems.items()}
    rel = {name: np.asarray(sim.harmonics)[1:] / np.asarray(sim.harmonics)[1] for name, sim in results.items()}
    keys = {"shift_mm": shift * 1e3, "u0": ctx.settings.spectrum_voltage,
            "h2_sym": float(rel["symmetric"][1]), "h2_asym": float(rel["asymmetric"][1]),
            "h3_sym": float(rel["symmetric"][2]), "h3_asym": float(rel["asymmetric"][2]),
            "strain_sym": float(results["symmetric"].peak_strain),
            "strain_asym": float(results["asymmetric"].peak_strain),
            "table2_ratio": abs(table2.h) * ctx.settings.spectrum_voltage / table2.c,
            "d1": mat.d31_1, "e1": mat.youngs_modulus_1}
    sentence = _sentence(keys)
    table = Table({"harmonic": np.arange(1, len(rel["symmetric"]) + 1),
                   "symmetric (m)": np.asarray(results["symmetric"].harmonics)[1:],
                   "asymmetric (m)": np.asarray(results["asymmetric"].harmonics)[1:]})
    data = {name: {"frequency_hz": float(sim.frequency_hz), "voltage_V": float(sim.voltage),
                   "harmonics_m": sim.harmonics, "relative": rel[name], "peak_strain": sim.peak_strain,
                   "settled": sim.settled, "time_s": sim.time, "displacement_m": sim.displacement_m}
            for name, sim in results.items()}
    data["patch_shift_m"] = shift
    data["asymmetric_material"] = {"d31_1": mat.d31_1, "youngs_modulus_1": mat.youngs_modulus_1}
    return StepOutput(sentence, keys, data, table, _figure(ctx, results, shift))
