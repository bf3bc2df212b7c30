"""Single-mode coefficients of eq. (26) as functions of the parameters being identified.

The section law is linear in the enthalpy coefficients, so for fixed E_c^(0), d31^(0),
geometry and shapes every single-mode coefficient is affine in the fitted material's
mu = (E1, E2, gamma1, gamma2) of eq. (9); m, c and f do not depend on mu.
:class:`CoefficientTemplates` builds that map once from five reduced models on modes
computed once; damping is d = alpha m + beta c (eq. 28).

A *frequency scale* s multiplies the linear stiffness, c -> s^2 c, leaving the forcing and
the non-linear terms: :func:`scale_stiffness` realises it as E_b, E_c^(0) x s^2 and
d31^(0) / s^2 with gamma0..gamma2 kept, so every frequency is multiplied by s.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import PiezobeamError
from ..hb.oscillator import SingleModeOscillator
from ..system import Material, PiezoBeam
from ..system.convention import d31_1_from_gamma1, d31_2_from_gamma2
from ..system.model import rayleigh

__all__ = ["CoefficientTemplates", "nonlinear_scalars", "scale_material", "scale_stiffness",
           "MATERIAL_PARAMETERS"]

MATERIAL_PARAMETERS = ("youngs_modulus_1", "youngs_modulus_2", "d31_1", "d31_2")


def nonlinear_scalars(material: Material) -> np.ndarray:
    """mu = (E1, E2, gamma1, gamma2) of eq. (9), shape (4,)."""
    return np.array([material.youngs_modulus_1, material.youngs_modulus_2, material.gamma1, material.gamma2])


def _with_scalars(material: Material, mu) -> Material:
    """The material whose (E1, E2, gamma1, gamma2) are ``mu`` (E0, d0 kept)."""
    e1, e2, g1, g2 = (float(v) for v in mu)
    e0, d0 = material.youngs_modulus, material.d31
    d1 = d31_1_from_gamma1(g1, e0, e1, d0)
    return replace(material, youngs_modulus_1=e1, youngs_modulus_2=e2, d31_1=d1,
                   d31_2=d31_2_from_gamma2(g2, e0, e1, e2, d0, d1))


def scale_material(material: Material, s: float) -> Material:
    """The material with E0 s^2 and d0 / s^2, with gamma0, gamma1, gamma2, E1, E2 kept."""
    if s == 1.0:
        return material
    scaled = replace(material, youngs_modulus=material.youngs_modulus * s * s, d31=material.d31 / (s * s))
    return _with_scalars(scaled, nonlinear_scalars(material))


def scale_stiffness(system: PiezoBeam, s: float) -> PiezoBeam:
    """The system whose linear stiffness is s^2 times larger, all else equal (module docstring)."""
    if s == 1.0:
        return system
    beam = replace(system.beam, youngs_modulus=system.beam.youngs_modulus * s * s)
    return replace(system, beam=beam, materials=tuple(scale_material(m, s) for m in system.materials))


@dataclass(frozen=True, eq=False)
class CoefficientTemplates:
    """Affine map from (s, alpha, beta, mu, zeta) to the single-mode coefficients of ``modes``.

    ``mass``, ``stiffness``, ``forcing`` (k,) at s = 1; ``base`` (k, 4) the (eps1, q, h, g) at
    the fitted material's mu = 0 and ``slope`` (k, 4, 4) their derivative in mu;
    ``loss_base`` (k, 2), ``loss_slope`` (k, 2, 2) the same for the non-linear damping
    (mu2, mu3) in the fitted material's (zeta_2, zeta_3) = ``losses`` (docs/damping.md);
    ``strain_per_unit_p`` the peak ceramic strain per unit modal amplitude.
    """

    modes: tuple
    mass: np.ndarray
    stiffness: np.ndarray
    forcing: np.ndarray
    base: np.ndarray
    slope: np.ndarray
    material: str
    strain_per_unit_p: np.ndarray
    loss_base: np.ndarray
    loss_slope: np.ndarray
    losses: np.ndarray
    electrostriction: np.ndarray

    @classmethod
    def build(cls, system: PiezoBeam, material: str, modes, modal) -> CoefficientTemplates:
        """From reduced models of ``system`` on the shapes ``modal`` (0-based ``modes``)."""
        modes = tuple(sorted({int(k) for k in modes}))
        mat = system.material(material)
        ref = max(abs(mat.youngs_modulus), 1.0)
        probes = [np.zeros(4)] + [np.eye(4)[i] * ref for i in range(4)]
        values = [_diagonal(system.with_materials(_with_scalars(mat, mu)), modes, modal) for mu in probes]
        lin, nl0, strain = values[0]
        slope = np.stack([(v[1] - nl0) / ref for v in values[1:]], axis=-1)
        loss_base, loss_slope, fe = _loss_templates(system, mat, modes, modal)
        return cls(modes, lin[:, 0], lin[:, 1], lin[:, 2], nl0, slope, material, strain, loss_base, loss_slope,
                   np.array([mat.strain_damping_2, mat.rate_damping_3]), fe)

    def values(self, mu, alpha: float, beta: float, s: float = 1.0, losses=None) -> dict[str, np.ndarray]:
        """Field of :class:`~piezobeam.hb.SingleModeOscillator` -> (k,) array, not validated (a
        difference step may leave the admissible set)."""
        nl = self.base + self.slope @ np.asarray(mu, dtype=float)
        c = s * s * self.stiffness
        mu23 = self.loss_base + self.loss_slope @ (self.losses if losses is None else np.asarray(losses, float))
        return {"m": self.mass, "d": rayleigh(alpha, beta, self.mass, c), "c": c, "eps1": nl[:, 0],
                "f": self.forcing, "g": nl[:, 3], "q": nl[:, 1], "h": nl[:, 2],
                "mu2": mu23[:, 0], "mu3": mu23[:, 1], "fe": self.electrostriction}

    def coefficients(self, mu, alpha: float, beta: float, s: float = 1.0,
                     losses=None) -> dict[int, SingleModeOscillator]:
        """0-based mode -> its validated oscillator (PiezobeamError for negative damping or
        non-finite values)."""
        v = self.values(mu, alpha, beta, s, losses)  # in the field order of SingleModeOscillator
        return {k: SingleModeOscillator(*row) for k, row in zip(self.modes, zip(*(a.tolist() for a in v.values())))}

    def natural_frequencies(self, s: float = 1.0) -> np.ndarray:
        """sqrt(c/m) of each mode, rad/s, shape (k,)."""
        return s * np.sqrt(self.stiffness / self.mass)


def _diagonal(system: PiezoBeam, modes, modal):
    """(m, c, f), (eps1, q, h, g) and strain per unit p of each mode, shapes (k, 3), (k, 4), (k,)."""
    from ..rom import reduced_model

    rom = reduced_model(system, modes=modes, modal=modal)
    osc = _oscillators(rom)
    lin = np.array([[o.m, o.c, o.f] for o in osc])
    nl = np.array([[o.eps1, o.q, o.h, o.g] for o in osc])
    strain = np.asarray(rom.peak_strain(np.eye(len(modes))), dtype=float).reshape(len(modes))
    return lin, nl, strain


def _oscillators(rom) -> list[SingleModeOscillator]:
    """The single-mode oscillator of every shape function of ``rom`` (its diagonal, eq. 26)."""
    try:
        return [SingleModeOscillator.from_model(rom, i) for i in range(rom.n)]
    except PiezobeamError as err:
        raise PiezobeamError(f"identification: {err}") from None


def _loss_templates(system: PiezoBeam, material: Material, modes, modal):
    """(mu2, mu3) of each mode at zeta = 0, their slopes per unit zeta (the damping tensors are
    linear in zeta: three reduced models give them exactly), and fe of each mode."""
    from ..rom import reduced_model

    def losses(z2, z3):
        mat = replace(material, strain_damping_2=z2, rate_damping_3=z3)
        osc = _oscillators(reduced_model(system.with_materials(mat), modes=modes, modal=modal))
        return np.array([[o.mu2, o.mu3] for o in osc]), np.array([o.fe for o in osc])

    base, fe = losses(0.0, 0.0)
    slope = np.stack([losses(1.0, 0.0)[0] - base, losses(0.0, 1.0)[0] - base], axis=-1)
    return base, slope, fe
