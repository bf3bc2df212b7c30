"""Immutable description of a piezo-beam system.

A :class:`PiezoBeam` is a beam (:class:`Beam`), any number of piezoceramic
:class:`Patch` es bonded to its faces, the :class:`~piezobeam.system.material.Material` s
they are made of, Rayleigh :class:`Damping` (eq. 28) and an optional measurement point.
All values are SI.  Objects validate themselves on construction and raise
:class:`~piezobeam.errors.ConfigError` naming the offending field; solvers never mutate
them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ConfigError, ParameterError
from .material import Material

__all__ = ["Beam", "Patch", "Damping", "PiezoBeam", "BOUNDARY_CONDITIONS", "FACES", "CONVENTIONS",
           "GEOMETRIES", "check_position", "require_system", "RANGES"]

BOUNDARY_CONDITIONS = ("clamped", "free", "pinned", "sliding")
FACES = ("both", "top", "bottom")
CONVENTIONS = ("consistent", "paper")
# Beam theories (docs/geometry.md): geometrically linear; mid-plane stretching between axially
# restrained ends; the inextensible beam (non-linear curvature and longitudinal inertia).
GEOMETRIES = ("linear", "stretching", "inextensible")


# Physical ranges (SI) of the positive properties, wide enough for unit-normalised models
# (l = E = rho = 1).  A value outside is a typing or unit error ("3 parsec", 1e-300 Pa) and
# would only make the analyses meaningless or endless.
RANGES = {
    "length": (1e-7, 1e4),           # 0.1 um to 10 km: beam and patch dimensions
    "density": (1e-3, 1e6),          # kg/m^3
    "youngs_modulus": (1e-3, 1e14),  # Pa
}
# Largest magnitude of the non-linear coefficients: beyond it their terms overflow at the
# strains of any steady state (|S| up to ~1e-2) or dwarf the linear ones by 1e20.
COEFFICIENT_LIMIT = {"youngs_modulus_1": 1e30, "youngs_modulus_2": 1e34, "d31": 1.0, "d31_1": 1e6,
                     "d31_2": 1e8, "permittivity_33T": 1.0, "electrostriction_31": 1e-6,
                     "strain_damping_2": 1e25, "rate_damping_3": 1e30}
# Coefficients that are magnitudes of a loss: a negative value would feed energy in.
NON_NEGATIVE = ("permittivity_33T", "strain_damping_2", "rate_damping_3")


def _positive(value: float, name: str, kind: str | None = None) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ConfigError(name, f"expected a finite number, got {value!r}")
    if value <= 0:
        raise ConfigError(name, f"must be positive, got {value!r}")
    if kind is not None:
        lo, hi = RANGES[kind]
        if not lo <= value <= hi:
            unit = {"length": "m", "density": "kg/m^3", "youngs_modulus": "Pa"}[kind]
            raise ConfigError(name, f"{value:g} {unit} is outside the physical range {lo:g} to {hi:g} {unit}")


def check_position(x, length: float, what: str = "point", start: float = 0.0):
    """``x`` (a number or array, m) if every value lies on start <= x <= length.

    Raises
    ------
    PiezobeamError
        Naming ``what``, for a non-numeric, non-finite or off-beam position.
    """
    from ..errors import PiezobeamError

    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{what}: expected a position in m, got {x!r}") from None
    tol = 1e-9 * (length - start)
    bad = ~np.isfinite(arr) | (arr < start - tol) | (arr > length + tol)
    if np.any(bad):
        shown = ", ".join(f"{v:g}" for v in np.atleast_1d(arr)[np.atleast_1d(bad)][:3])
        raise PiezobeamError(f"{what}: {shown} m lies outside the beam ({start:g} to {length:g} m)")
    return float(arr) if arr.ndim == 0 else np.clip(arr, start, length)


def require_system(system, what: str = "system") -> PiezoBeam:
    """``system`` if it is a :class:`PiezoBeam`, else a PiezobeamError saying how to get one."""
    from ..errors import PiezobeamError

    if isinstance(system, PiezoBeam):
        return system
    hint = " (read a file with piezobeam.system.load(path) first)" if isinstance(system, (str, bytes)) or \
        hasattr(system, "__fspath__") else ""
    raise PiezobeamError(f"{what}: expected a PiezoBeam, got {type(system).__name__} {system!r:.60}{hint}")


def _finite(value: float, name: str) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ConfigError(name, f"expected a finite number, got {value!r}")


@dataclass(frozen=True)
class Beam:
    """The host beam: Euler-Bernoulli, rectangular section, 0 <= x <= length.

    ``left`` and ``right`` are the boundary conditions at x = 0 and x = length:
    one of ``clamped``, ``free``, ``pinned``, ``sliding`` (w' = 0, shear force = 0).
    """

    length: float
    width: float
    thickness: float
    density: float
    youngs_modulus: float
    left: str = "clamped"
    right: str = "free"
    geometry: str = "linear"

    def __post_init__(self):
        for name, kind in (("length", "length"), ("width", "length"), ("thickness", "length"),
                           ("density", "density"), ("youngs_modulus", "youngs_modulus")):
            _positive(getattr(self, name), f"beam.{name}", kind)
        for name in ("left", "right"):
            bc = getattr(self, name)
            if bc not in BOUNDARY_CONDITIONS:
                raise ConfigError(
                    f"beam.{name}",
                    f"unknown boundary condition {bc!r}; expected one of {', '.join(BOUNDARY_CONDITIONS)}",
                )
        self._check_geometry()

    def _check_geometry(self) -> None:
        """The beam theory must be defined for the supports (a free end cannot hold an axial force)."""
        if self.geometry not in GEOMETRIES:
            raise ConfigError("beam.geometry", f"unknown beam theory {self.geometry!r}; expected one of "
                                               f"{', '.join(GEOMETRIES)}")
        free = [end for end in ("left", "right") if getattr(self, end) == "free"]
        supports = f"{self.left}-{self.right}"
        if self.geometry == "stretching" and free:
            raise ConfigError("beam.geometry", f"mid-plane stretching needs both ends held axially, but the "
                                               f"{supports} beam's {free[0]} end is free; use geometry = "
                                               "\"inextensible\" for a beam with a free end")
        if self.geometry == "inextensible" and len(free) != 1:
            reason = ("neither end is free, so the beam cannot shorten without stretching; use geometry = "
                      "\"stretching\"" if not free else "both ends are free, so no end holds the beam axially")
            raise ConfigError("beam.geometry", f"the inextensible theory needs exactly one free end, but on the "
                                               f"{supports} beam {reason}")

    @property
    def material(self) -> Material:
        return Material("beam", self.density, self.youngs_modulus)

    @property
    def has_rigid_modes(self) -> bool:
        """True when the supports allow rigid-body motion (zero natural frequencies)."""
        constrains_w = {"clamped": 1, "pinned": 1, "free": 0, "sliding": 0}
        constrains_slope = {"clamped": 1, "sliding": 1, "free": 0, "pinned": 0}
        w = constrains_w[self.left] + constrains_w[self.right]
        slope = constrains_slope[self.left] + constrains_slope[self.right]
        # Rigid translation needs no w-constraint; rigid rotation needs w constrained at most once
        # and no slope constraint.
        return w == 0 or (w == 1 and slope == 0)


@dataclass(frozen=True)
class Patch:
    """A piezoceramic patch over start <= x <= start + length.

    ``faces`` is ``both`` (one layer on each face, the paper's set-up), ``top`` or
    ``bottom``.  The field in a layer is E_z = polarity * (+U/h_c on top, -U/h_c on the
    bottom), so that a positive voltage bends the beam the same way from either face.
    ``width`` defaults to the beam's width.
    """

    start: float
    length: float
    thickness: float
    material: str
    faces: str = "both"
    width: float | None = None
    polarity: int = 1

    @property
    def end(self) -> float:
        return self.start + self.length

    def layer_faces(self) -> tuple[str, ...]:
        return ("top", "bottom") if self.faces == "both" else (self.faces,)


def rayleigh(alpha, beta, mass, stiffness):
    """D = alpha M + beta K (eq. 28), the one place the Rayleigh law is written; unchecked, for
    a difference step that leaves alpha, beta >= 0 (:meth:`Damping.matrix` for a system's)."""
    return alpha * mass + beta * stiffness


@dataclass(frozen=True)
class Damping:
    """Rayleigh damping D = alpha M + beta K, eq. (28)."""

    alpha: float = 0.0
    beta: float = 0.0

    def matrix(self, mass, stiffness):
        """D = alpha M + beta K (eq. 28) for matrices of any kind: dense, sparse, per element
        (:func:`rayleigh`)."""
        return rayleigh(self.alpha, self.beta, mass, stiffness)

    def __post_init__(self):
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            _finite(v, f"damping.{name}")
            if v < 0:
                raise ConfigError(f"damping.{name}", f"must not be negative, got {v!r}")
        if self.alpha > 1e6 or self.beta > 1.0:
            raise ConfigError("damping.alpha" if self.alpha > 1e6 else "damping.beta",
                              f"beyond the physical range (alpha <= 1e6 1/s, beta <= 1 s), got "
                              f"alpha = {self.alpha:g}, beta = {self.beta:g}")


@dataclass(frozen=True)
class PiezoBeam:
    """A complete piezo-beam system.

    Parameters
    ----------
    beam : Beam
    patches : tuple of Patch
    materials : tuple of Material
        Every material a patch names, by ``Material.name``.
    damping : Damping
    measurement_point : float or None
        x at which responses are reported by default, m.
    convention : {'consistent', 'paper'}
        How the non-linear parameters are to be read (docs/paper-notes.md): the consistent
        derivation from the enthalpy, or the paper's printed eq. (27).
    allow_rigid_modes : bool
        Must be True for supports that admit rigid-body motion (e.g. free-free).
    """

    beam: Beam
    patches: tuple[Patch, ...] = ()
    materials: tuple[Material, ...] = ()
    damping: Damping = field(default_factory=Damping)
    measurement_point: float | None = None
    convention: str = "consistent"
    allow_rigid_modes: bool = False

    def __post_init__(self):
        object.__setattr__(self, "patches", tuple(self.patches))
        object.__setattr__(self, "materials", tuple(self.materials))
        if self.convention not in CONVENTIONS:
            raise ConfigError(
                "convention", f"unknown convention {self.convention!r}; expected one of {', '.join(CONVENTIONS)}"
            )
        names = [m.name for m in self.materials]
        for m in self.materials:
            if names.count(m.name) > 1:
                raise ConfigError(f"materials.{m.name}", "defined more than once")
            self._check_material(m)
        for i, p in enumerate(self.patches):
            self._check_patch(i, p, names)
        self._check_overlaps()
        if self.measurement_point is not None:
            _finite(self.measurement_point, "measurement.point")
            if not 0 <= self.measurement_point <= self.beam.length:
                raise ConfigError(
                    "measurement.point",
                    f"{self.measurement_point:g} m lies outside the beam (0 to {self.beam.length:g} m)",
                )
        if self.beam.has_rigid_modes and not self.allow_rigid_modes:
            raise ConfigError(
                "beam.allow_rigid_modes",
                f"a {self.beam.left}-{self.beam.right} beam has rigid-body modes (zero frequency); "
                "set allow_rigid_modes = true in [beam] if that is intended",
            )

    @staticmethod
    def _check_material(m: Material) -> None:
        where = f"materials.{m.name}"
        _positive(m.density, f"{where}.density", "density")
        _positive(m.youngs_modulus, f"{where}.youngs_modulus", "youngs_modulus")
        for name, limit in COEFFICIENT_LIMIT.items():
            _finite(getattr(m, name), f"{where}.{name}")
            if abs(getattr(m, name)) > limit:
                raise ConfigError(f"{where}.{name}", f"|{getattr(m, name):g}| is beyond the physical range "
                                                     f"(at most {limit:g} in SI units)")
        for name in NON_NEGATIVE:
            if getattr(m, name) < 0:
                raise ConfigError(f"{where}.{name}", f"must not be negative, got {getattr(m, name):g}"
                                  + (" (a negative loss would feed energy in)" if "damping" in name else ""))

    def _check_patch(self, i: int, p: Patch, material_names: list[str]) -> None:
        where = f"patches[{i}]"
        _finite(p.start, f"{where}.start")
        _positive(p.length, f"{where}.length", "length")
        _positive(p.thickness, f"{where}.thickness", "length")
        if p.width is not None:
            _positive(p.width, f"{where}.width", "length")
            if p.width > self.beam.width * (1 + 1e-12):
                raise ConfigError(f"{where}.width",
                                  f"{p.width:g} m is wider than the beam ({self.beam.width:g} m)")
        if p.start < 0:
            raise ConfigError(f"{where}.start", f"patch starts at {p.start:g} m, before the beam (x = 0)")
        if p.end > self.beam.length * (1 + 1e-12):
            raise ConfigError(
                f"{where}.length",
                f"patch ends at {p.end:g} m, beyond the beam's end ({self.beam.length:g} m)",
            )
        if p.faces not in FACES:
            raise ConfigError(f"{where}.faces", f"unknown face {p.faces!r}; expected one of {', '.join(FACES)}")
        if p.material not in material_names:
            known = ", ".join(material_names) or "none defined"
            raise ConfigError(f"{where}.material", f"unknown material {p.material!r} (known: {known})")
        if p.polarity not in (1, -1):
            raise ConfigError(f"{where}.polarity", f"must be 1 or -1, got {p.polarity!r}")

    def _check_overlaps(self) -> None:
        for face in ("top", "bottom"):
            on_face = sorted(
                (p.start, p.end, i) for i, p in enumerate(self.patches) if face in p.layer_faces()
            )
            for (_, e0, i0), (s1, _, i1) in zip(on_face, on_face[1:]):
                if s1 < e0 - 1e-12 * self.beam.length:
                    raise ConfigError(
                        f"patches[{i1}].start",
                        f"overlaps patches[{i0}] on the {face} face ({s1:g} m < {e0:g} m)",
                    )

    def material(self, name: str) -> Material:
        """The material called ``name``."""
        for m in self.materials:
            if m.name == name:
                return m
        names = ", ".join(repr(m.name) for m in self.materials)
        raise ParameterError("material", f"no material named {name!r} (the system has {names})")

    def check_point(self, x, what: str = "point"):
        """``x`` (m, number or array) if it lies on the beam, else a PiezobeamError naming ``what``."""
        return check_position(x, self.beam.length, what)

    @property
    def default_point(self) -> float:
        """The measurement point, else the free end, else mid-span."""
        if self.measurement_point is not None:
            return self.measurement_point
        if self.beam.right == "free":
            return self.beam.length
        if self.beam.left == "free":
            return 0.0
        return 0.5 * self.beam.length

    def with_convention(self, convention: str) -> PiezoBeam:
        return replace(self, convention=convention)

    def with_materials(self, *materials: Material) -> PiezoBeam:
        """A copy with the named materials replaced."""
        new = {m.name: m for m in materials}
        return replace(self, materials=tuple(new.get(m.name, m) for m in self.materials))

    def without_patches(self) -> PiezoBeam:
        """The bare beam (used for the bare-beam shape functions of section 5)."""
        return replace(self, patches=(), materials=())
