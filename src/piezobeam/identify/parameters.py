"""The parameters that can be identified, their scales, bounds and starting points.

The fit works on x_i = v_i / scale_i, each scale the parameter's *natural* size at the
strain S_ref the data reach, where its term in eqs. (6)-(7) equals the linear one (E1 ~
E0 / S_ref, E2 ~ E0 / S_ref^2, d1 ~ |d0| / S_ref, d2 ~ |d0| / S_ref^2), or the start when
larger than a thousandth of that; alpha, beta scale with a damping ratio of 1e-3 at the
lowest fitted mode, the non-linear damping with a loss factor of 2e-3 at S_ref.  The same
scales column-scale the Jacobian of the identifiability analysis.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.stats import qmc

from ..errors import PiezobeamError
from ..system import Damping, Material, PiezoBeam
from .coefficients import MATERIAL_PARAMETERS, nonlinear_scalars, scale_material, scale_stiffness

__all__ = ["PARAMETERS", "FREQUENCY_SCALE", "QUANTITIES", "UNITS", "PRIORITY", "ParameterSpace", "check_names",
           "number", "start_points", "with_value", "balanced_scales"]

LOSS_PARAMETERS = ("strain_damping_2", "rate_damping_3")
PARAMETERS = MATERIAL_PARAMETERS + ("alpha", "beta") + LOSS_PARAMETERS
FREQUENCY_SCALE = "frequency_scale"
#: name -> (unit, kind of :mod:`piezobeam.system.units` its values are read as)
QUANTITIES = {"youngs_modulus_1": ("Pa", "pressure"), "youngs_modulus_2": ("Pa", "pressure"),
              "d31_1": ("m/V", "d31"), "d31_2": ("m/V", "d31"), "alpha": ("1/s", "rate"), "beta": ("s", "time"),
              FREQUENCY_SCALE: ("", "dimensionless"), "strain_damping_2": ("Pa s", "viscosity"),
              "rate_damping_3": ("Pa s^3", "viscosity_rate3")}
UNITS = {name: unit for name, (unit, _) in QUANTITIES.items()}
# Which parameter represents a combination the data fix, when only the combination is
# determined (docs/identification.md): frequency scale, then E2, d2, damping, E1, d1 last.
PRIORITY = (FREQUENCY_SCALE, "youngs_modulus_2", "d31_2", "alpha", "beta", "d31_1", "youngs_modulus_1")
_ZETA = 1e-3
SPREAD = 1.5  # decades of the start points either side of the start


def number(value, name: str, sign: str = "", what: str = "") -> float:
    """``value`` as a finite float, ``positive`` or ``non-negative`` if ``sign`` says so; else
    PiezobeamError naming ``name`` (and ``what`` it is)."""
    about = f" ({what})" if what else ""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name}: expected a number{about}, got {value!r}") from None
    if not (np.isfinite(v) and (v > 0 if sign == "positive" else v >= 0 if sign else True)):
        raise PiezobeamError(f"{name}: expected a {sign + ' ' if sign else ''}finite number{about}, got {value!r}")
    return v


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
    """Maps the dimensionless fit vector x to values, a system and model inputs: ``names``
    (``frequency_scale`` last when calibrated), ``start``, ``scale``, ``lower``, ``upper`` (SI),
    the ``system`` the fit starts from, and for a subspace the values its parent's other
    parameters are ``frozen`` at.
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
        """Scales and bounds (module docstring) from S_ref ``strain``, the natural circular frequency
        ``omega`` of the lowest fitted mode, ``start`` and ``bounds`` (name -> (lower, upper)) by
        name, and the start of a fitted ``frequency_scale``.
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
    """The start and ``count - 1`` scrambled Halton points spread log-uniformly SPREAD decades
    either side of it (material parameters change sign with probability 1/4, a frequency
    scale is spread by +-5 %), clipped into ``bounds``.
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


def balanced_scales(space: ParameterSpace, strain: float) -> ParameterSpace:
    """Scales shrunk so that a unit of x moves no non-linear scalar mu beyond its natural size (mu
    is bilinear: with Table 2's d31^(1) a change of E1 by E0 / S_ref moves gamma2 by 1e3 times
    its natural size, and a difference step would leave the branch).
    """
    mat = space.system.material(space.material)
    e0, d0, S = abs(mat.youngs_modulus), abs(mat.d31), max(strain, 1e-12)
    natural = np.array([e0 / S, e0 / S**2, e0 * d0 / S, e0 * d0 / S**2])
    mu0 = space.model_inputs(space.values(space.x0))[0]
    factor = np.ones(len(space.names))
    for i in range(len(space.names)):
        x = space.x0.copy()
        x[i] += 1.0
        change = np.max(np.abs(space.model_inputs(space.values(x))[0] - mu0) / natural)
        if change > 1.0:
            factor[i] = 1.0 / change
    return space.rescaled(factor)
