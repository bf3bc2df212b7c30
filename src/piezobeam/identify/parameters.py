"""The parameters that can be identified, their scales, bounds and starting points.

The fit works on dimensionless x_i = v_i / scale_i.  Values differ by some thirty orders of
magnitude (E_c^(2) ~ 1e18 Pa, d31^(1) ~ 1e-6 m/V), so each scale is the parameter's
*natural* size at the strain S_ref reached in the measurements: the value at which its term
in eqs. (6)-(7) equals the linear one,

    E1 ~ E0 / S_ref,   E2 ~ E0 / S_ref^2,   d1 ~ |d0| / S_ref,   d2 ~ |d0| / S_ref^2,

or the starting value when that is larger than a thousandth of it; alpha and beta scale
with a damping ratio of 1e-3 at the lowest fitted mode (alpha ~ 2 zeta omega,
beta ~ 2 zeta / omega) unless the start is non-zero.  The non-linear damping coefficients
(docs/damping.md) scale with a loss factor of 2e-3 at S_ref, zeta_2 ~ 8e-3 E0 / (omega S_ref^2)
and zeta_3 ~ 8e-3 E0 / (3 omega^3 S_ref^2).  The same scales column-scale the Jacobian for
the identifiability analysis.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.stats import qmc

from ..errors import PiezobeamError
from ..system import Damping, Material, PiezoBeam
from .coefficients import MATERIAL_PARAMETERS, nonlinear_scalars, scale_material, scale_stiffness

__all__ = ["PARAMETERS", "FREQUENCY_SCALE", "UNITS", "PRIORITY", "ParameterSpace", "check_names", "start_points",
           "with_value"]

LOSS_PARAMETERS = ("strain_damping_2", "rate_damping_3")
PARAMETERS = MATERIAL_PARAMETERS + ("alpha", "beta") + LOSS_PARAMETERS
FREQUENCY_SCALE = "frequency_scale"
UNITS = {"youngs_modulus_1": "Pa", "youngs_modulus_2": "Pa", "d31_1": "m/V", "d31_2": "m/V",
         "alpha": "1/s", "beta": "s", FREQUENCY_SCALE: "",
         "strain_damping_2": "Pa s", "rate_damping_3": "Pa s^3"}
# Which parameter represents a combination the data fix, when only the combination is
# determined (docs/identification.md): frequency scale, then E2, d2, damping, E1, d1 last.
PRIORITY = (FREQUENCY_SCALE, "youngs_modulus_2", "d31_2", "alpha", "beta", "d31_1", "youngs_modulus_1")
_ZETA = 1e-3
SPREAD = 1.5  # decades of the start points either side of the start


def check_names(names) -> tuple[str, ...]:
    """The parameter names, validated; unknown names raise listing the valid ones."""
    if isinstance(names, str):
        names = [n for n in names.split(",")]
    out = []
    for n in names:
        n = n.strip()
        if n not in PARAMETERS:
            raise PiezobeamError(f"unknown parameter {n!r}; the parameters that can be fitted are "
                                 f"{', '.join(PARAMETERS)}")
        if n in out:
            raise PiezobeamError(f"parameter {n!r} given twice")
        out.append(n)
    if not out:
        raise PiezobeamError(f"no parameters to fit; choose from {', '.join(PARAMETERS)}")
    return tuple(out)


@dataclass(frozen=True, eq=False)
class ParameterSpace:
    """Maps the dimensionless fit vector x to parameter values, a system and model inputs.

    Attributes
    ----------
    names : tuple of str
        Fitted parameters (``frequency_scale`` last when the frequency is calibrated).
    start : ndarray, shape (p,)
        Starting values, SI.
    scale : ndarray, shape (p,)
        x = value / scale.
    lower, upper : ndarray, shape (p,)
        Bounds on the values, SI.
    system : PiezoBeam
        The system the fit starts from (already calibrated if a natural frequency was set).
    material : str
    frozen : dict
        For a subspace: the values (SI) its parent's other parameters are held at.
    """

    names: tuple
    start: np.ndarray
    scale: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    system: PiezoBeam
    material: str
    frozen: dict = field(default_factory=dict)

    @classmethod
    def build(cls, system: PiezoBeam, material: str, names, strain: float, omega: float,
              start: dict | None = None, bounds: dict | None = None,
              frequency_scale: float | None = None) -> ParameterSpace:
        """Scales and bounds for ``names`` (module docstring).

        Parameters
        ----------
        strain : float
            S_ref, the peak ceramic strain the data reach (estimated linearly).
        omega : float
            Natural circular frequency of the lowest fitted mode, rad/s.
        start : dict, optional
            Starting values overriding the system's.
        bounds : dict, optional
            name -> (lower, upper).
        frequency_scale : float, optional
            Start of the fitted frequency scale s; adds ``frequency_scale`` to the names.
        """
        names = tuple(names) + ((FREQUENCY_SCALE,) if frequency_scale is not None else ())
        current = _current(system, material, frequency_scale or 1.0)
        start = {**current, **(start or {})}
        unknown = set(start) - set(current)
        if unknown:
            raise PiezobeamError(f"start values given for unknown parameters {', '.join(sorted(unknown))}")
        mat = system.material(material)
        natural = _natural(mat, max(strain, 1e-12), omega)
        v0 = np.array([float(start[n]) for n in names])
        scale = np.array([_scale(n, v, natural[n]) for n, v in zip(names, v0)])
        lo, hi = zip(*(_bounds(n, (bounds or {}).get(n)) for n in names))
        return cls(names, v0, scale, np.array(lo), np.array(hi), system, material)

    @property
    def x0(self) -> np.ndarray:
        return self.start / self.scale

    @property
    def x_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lower / self.scale, self.upper / self.scale

    def rescaled(self, factor) -> ParameterSpace:
        """The same space with every scale multiplied by ``factor`` (shape (p,))."""
        return replace(self, scale=self.scale * np.asarray(factor, float))

    def values(self, x) -> dict[str, float]:
        """Every parameter's value (fitted from x, the others from the system)."""
        values = _current(self.system, self.material, 1.0)
        values[FREQUENCY_SCALE] = 1.0
        values.update({n: float(v) for n, v in zip(self.names, np.asarray(x) * self.scale)})
        return values

    def fitted_material(self, values: dict) -> Material:
        """The material at these values (E0, d0 scaled by the frequency scale)."""
        s = values[FREQUENCY_SCALE]
        base = scale_material(self.system.material(self.material), s)
        return replace(base, **{n: values[n] for n in MATERIAL_PARAMETERS + LOSS_PARAMETERS
                                if n in self.names})

    def model_inputs(self, values: dict):
        """(mu, alpha, beta, s, losses) for CoefficientTemplates.coefficients."""
        return (nonlinear_scalars(self.fitted_material(values)), values["alpha"], values["beta"],
                values[FREQUENCY_SCALE], np.array([values[n] for n in LOSS_PARAMETERS]))

    def system_at(self, values: dict) -> PiezoBeam:
        """The system at these values: stiffness scaled, material and damping replaced."""
        s = values[FREQUENCY_SCALE]
        scaled = scale_stiffness(self.system, s)
        return replace(scaled.with_materials(self.fitted_material(values)),
                       damping=Damping(values["alpha"], values["beta"]))

    def subspace(self, keep, x) -> tuple[ParameterSpace, np.ndarray]:
        """The space of the parameters ``keep`` only, the others frozen at their values in x.

        Returns the new space and its x (from the full-space x).
        """
        idx = [self.names.index(n) for n in keep]
        current = np.asarray(x, float) * self.scale
        frozen = {n: float(v) for n, v in zip(self.names, current) if n not in keep}
        system = self.system
        s = frozen.pop(FREQUENCY_SCALE, None)
        if s is not None:
            system = scale_stiffness(system, s)
        if frozen:
            values = {**_current(system, self.material, 1.0), **frozen}
            changes: dict[str, Any] = {n: v for n, v in frozen.items() if n in MATERIAL_PARAMETERS + LOSS_PARAMETERS}
            mat = replace(system.material(self.material), **changes)
            system = replace(system.with_materials(mat),
                             damping=Damping(values["alpha"], values["beta"]))
        held = {n: float(v) for n, v in zip(self.names, current) if n not in keep}
        sub = ParameterSpace(tuple(keep), current[idx], self.scale[idx], self.lower[idx],
                             self.upper[idx], system, self.material, held)
        return sub, np.asarray(x)[idx]


def _current(system: PiezoBeam, material: str, s: float) -> dict[str, float]:
    mat = system.material(material)
    out = {n: float(getattr(mat, n)) for n in MATERIAL_PARAMETERS + LOSS_PARAMETERS}
    out.update(alpha=system.damping.alpha, beta=system.damping.beta)
    out[FREQUENCY_SCALE] = float(s)
    return out


def _natural(mat: Material, strain: float, omega: float) -> dict[str, float]:
    e0, d0 = mat.youngs_modulus, abs(mat.d31) or 1e-10
    return {"youngs_modulus_1": e0 / strain, "youngs_modulus_2": e0 / strain**2,
            "d31_1": d0 / strain, "d31_2": d0 / strain**2,
            "alpha": 2 * _ZETA * omega, "beta": 2 * _ZETA / omega, FREQUENCY_SCALE: 0.01,
            "strain_damping_2": 8 * _ZETA * e0 / (omega * strain**2),
            "rate_damping_3": 8 * _ZETA * e0 / (3 * omega**3 * strain**2)}


def _scale(name: str, start: float, natural: float) -> float:
    if name == FREQUENCY_SCALE:
        return natural
    return abs(start) if abs(start) >= 1e-3 * natural else natural


def _bounds(name: str, given) -> tuple[float, float]:
    if given is not None:
        lo, hi = (float(v) for v in given)
        if not lo < hi:
            raise PiezobeamError(f"bounds of {name}: lower must be below upper, got ({lo:g}, {hi:g})")
        if name in ("alpha", "beta") + LOSS_PARAMETERS and lo < 0:
            raise PiezobeamError(f"bounds of {name}: damping must not be negative, got lower bound {lo:g}")
        return lo, hi
    if name in ("alpha", "beta") + LOSS_PARAMETERS:
        return 0.0, np.inf
    if name == FREQUENCY_SCALE:
        return 0.5, 2.0
    return -np.inf, np.inf


def start_points(names, x0, bounds, count: int, seed: int) -> list[np.ndarray]:
    """The start and ``count - 1`` points spread log-uniformly SPREAD decades either side of it.

    Halton points (scrambled, ``seed``); material parameters change sign with probability 1/4,
    a frequency scale is spread by +-5 %.
    """
    x0 = np.asarray(x0, float)
    points = [x0]
    if count <= 1 or x0.size == 0:
        return points
    p = x0.size
    u = qmc.Halton(d=2 * p, scramble=True, seed=seed).random(count - 1)
    lo, hi = bounds
    for row in u:
        x = np.empty(p)
        for i, name in enumerate(names):
            if name == FREQUENCY_SCALE:
                x[i] = x0[i] * (1.0 + 0.05 * (2 * row[i] - 1))
                continue
            magnitude = (abs(x0[i]) or 1.0) * 10.0 ** (SPREAD * (2 * row[i] - 1))
            sign = np.sign(x0[i]) or 1.0
            if name in MATERIAL_PARAMETERS and row[p + i] > 0.75:
                sign = -sign
            x[i] = sign * magnitude
        points.append(np.clip(x, lo, hi))
    return points


def with_value(system, material: str, name: str, value: float):
    """The system with parameter ``name`` (a material parameter, alpha or beta) set to ``value``."""
    if name in MATERIAL_PARAMETERS:
        return system.with_materials(replace(system.material(material), **{name: float(value)}))
    return replace(system, damping=replace(system.damping, **{name: float(value)}))
