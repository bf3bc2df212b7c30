"""The piezoceramic rod in longitudinal vibration: immutable description objects.

A rod 0 <= x <= L of one piezoceramic, uniform cross-section A, poled along its length.
Electrodes on the end faces (``"ends"``) drive the 33-effect: field along x, the charge
uniform along the rod (Gauss's law).  Electrodes on two opposite side faces (``"sides"``,
rectangular sections only, the field across ``thickness``) drive the 31-effect with a
uniform field.  Each end is ``free``, ``fixed`` or carries a rigid ``mass``.

The material law is the paper's eqs. (6)-(8) written for the active effect
(docs/rod.md): E_c(S) = 1/s^E + E1 S + E2 S^2 and d(S) = d + d1 S + d2 S^2, with s^E, d the
33 (end electrodes) or 11 / 31 (side electrodes) constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["RodMaterial", "Rod", "SUPPORTS", "ELECTRODES"]

SUPPORTS = ("free", "fixed", "mass")
ELECTRODES = ("ends", "sides")


@dataclass(frozen=True)
class RodMaterial:
    """Linear data of a piezoceramic (a maker's data sheet) and the assumed non-linear law.

    Parameters
    ----------
    name : str
    compliance_33E, compliance_11E : float
        s33^E, s11^E, m^2/N (0 when not given; the active one must be positive).
    d33, d31 : float
        Piezoelectric charge constants, m/V.
    permittivity_33T : float
        epsilon_33^T, F/m.
    quality_factor : float
        Mechanical quality factor Qm (modal damping ratio 1/(2 Qm)); ``inf`` for none.
    youngs_modulus_1, youngs_modulus_2 : float
        E_c^(1), E_c^(2) of eq. (6) for the active direction, Pa.
    d_1, d_2 : float
        d^(1), d^(2) of eq. (7) for the active effect (d33 or d31), m/V.
    poisson_ratio : float
        nu for the lateral contraction (Rayleigh-Love correction only; the ratio of the
        lateral to the axial strain at constant field).
    strain_damping_2, rate_damping_3 : float, default 0
        zeta_2 (Pa s) and zeta_3 (Pa s^3) of the non-linear damping stress
        zeta_2 S^2 S' + zeta_3 S'^3, as for the beam's ceramic (docs/damping.md); >= 0.
    """

    name: str
    compliance_33E: float = 0.0
    compliance_11E: float = 0.0
    d33: float = 0.0
    d31: float = 0.0
    permittivity_33T: float = 0.0
    quality_factor: float = math.inf
    youngs_modulus_1: float = 0.0
    youngs_modulus_2: float = 0.0
    d_1: float = 0.0
    d_2: float = 0.0
    poisson_ratio: float = 0.0
    strain_damping_2: float = 0.0
    rate_damping_3: float = 0.0

    def __post_init__(self):
        where = f"materials.{self.name}"
        for key in ("compliance_33E", "compliance_11E", "permittivity_33T", "strain_damping_2",
                    "rate_damping_3"):
            if getattr(self, key) < 0:
                raise ConfigError(f"{where}.{key}", f"must not be negative, got {getattr(self, key)!r}")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ConfigError(f"{where}.poisson_ratio", f"must lie in (-1, 0.5), got {self.poisson_ratio!r}")
        if not self.quality_factor > 0:
            raise ConfigError(f"{where}.quality_factor", f"must be positive, got {self.quality_factor!r}")


@dataclass(frozen=True)
class Rod:
    """A piezoceramic rod (SI units).

    Parameters
    ----------
    length : float
        L, m.
    density : float
        rho, kg/m^3.
    material : RodMaterial
    width, thickness : float, optional
        Rectangular cross-section, m (the side electrodes lie on the faces ``thickness`` apart).
    diameter : float, optional
        Circular cross-section, m (exclusive with width/thickness).
    left, right : str
        ``free``, ``fixed`` or ``mass`` at x = 0 and x = L.
    left_mass, right_mass : float
        Rigid end masses, kg (only with ``mass``).
    electrodes : str
        ``ends`` (33-effect) or ``sides`` (31-effect).
    lateral_inertia : bool
        Rayleigh-Love correction: the kinetic energy of the lateral contraction,
        rho nu^2 r^2 (du'/dt)^2 / 2 per volume (r^2 = J/A), is added (docs/rod.md).
    measurement_point : float, optional
        Where the reported displacement is taken, m (default: x = L).
    name : str
    """

    length: float
    density: float
    material: RodMaterial
    width: float | None = None
    thickness: float | None = None
    diameter: float | None = None
    left: str = "free"
    right: str = "free"
    left_mass: float = 0.0
    right_mass: float = 0.0
    electrodes: str = "ends"
    lateral_inertia: bool = False
    measurement_point: float | None = None
    name: str = "rod"

    def __post_init__(self):
        for key in ("length", "density"):
            if not getattr(self, key) > 0:
                raise ConfigError(f"rod.{key}", f"must be positive, got {getattr(self, key)!r}")
        self._check_section()
        for end in ("left", "right"):
            self._check_support(end)
        if self.electrodes not in ELECTRODES:
            raise ConfigError("rod.electrodes", f"unknown face {self.electrodes!r}; expected one of "
                              f"{', '.join(ELECTRODES)} (end faces: 33-effect, side faces: 31-effect)")
        if self.electrodes == "sides" and self.diameter is not None:
            raise ConfigError("rod.electrodes", "side electrodes need a rectangular section (width, thickness)")
        active = "compliance_33E" if self.electrodes == "ends" else "compliance_11E"
        if not getattr(self.material, active) > 0:
            raise ConfigError(f"materials.{self.material.name}.{active}",
                              f"missing: {self.electrodes} electrodes use {active}")
        if not self.material.permittivity_33T > 0:
            raise ConfigError(f"materials.{self.material.name}.permittivity_33T", "missing: must be positive")
        if not self.permittivity_S > 0:
            raise ConfigError(f"materials.{self.material.name}", "coupling factor k >= 1: the data are inconsistent "
                                                               f"(k^2 = {self.coupling**2:.4g})")
        if self.lateral_inertia and self.material.poisson_ratio == 0:
            raise ConfigError(f"materials.{self.material.name}.poisson_ratio",
                              "missing: rod.lateral_inertia needs the Poisson ratio")
        if self.measurement_point is not None and not 0 <= self.measurement_point <= self.length:
            raise ConfigError("rod.measurement_point", f"must lie on the rod (0 to {self.length} m), "
                                                       f"got {self.measurement_point!r}")

    def _check_section(self):
        rect = self.width is not None or self.thickness is not None
        if rect and self.diameter is not None:
            raise ConfigError("rod.diameter", "give either diameter (circular) or width and thickness "
                                              "(rectangular), not both")
        if self.diameter is None and (self.width is None or self.thickness is None):
            missing = "thickness" if self.width is not None else "width"
            raise ConfigError(f"rod.{missing}" if rect else "rod.diameter",
                              "missing: a cross-section needs diameter, or width and thickness")
        for key in ("width", "thickness", "diameter"):
            value = getattr(self, key)
            if value is not None and not value > 0:
                raise ConfigError(f"rod.{key}", f"must be positive, got {value!r}")

    def _check_support(self, end):
        kind, mass = getattr(self, end), getattr(self, f"{end}_mass")
        if kind not in SUPPORTS:
            raise ConfigError(f"rod.{end}", f"unknown support {kind!r}; expected one of {', '.join(SUPPORTS)}")
        if kind == "mass" and not mass > 0:
            raise ConfigError(f"rod.{end}_mass", f"a 'mass' support needs a positive mass, got {mass!r}")
        if kind != "mass" and mass != 0:
            raise ConfigError(f"rod.{end}_mass", f"given, but rod.{end} is {kind!r}, not 'mass'")

    # -- derived quantities (one place) --------------------------------------------------
    def _rectangle(self) -> tuple[float, float]:
        """(width, thickness) of a rectangular section (checked present in __post_init__)."""
        if self.width is None or self.thickness is None:
            raise ConfigError("rod.width", "missing: the rod's section is not rectangular")
        return self.width, self.thickness

    @property
    def area(self) -> float:
        """Cross-section A, m^2."""
        if self.diameter is not None:
            return math.pi * self.diameter**2 / 4.0
        width, thickness = self._rectangle()
        return width * thickness

    @property
    def polar_radius_squared(self) -> float:
        """r^2 = J/A, m^2 (polar radius of gyration of the section)."""
        if self.diameter is not None:
            return self.diameter**2 / 8.0
        width, thickness = self._rectangle()
        return (width**2 + thickness**2) / 12.0

    @property
    def love_length_squared(self) -> float:
        """(nu r)^2 when the Rayleigh-Love correction is on, else 0, m^2."""
        return (self.material.poisson_ratio**2 * self.polar_radius_squared) if self.lateral_inertia else 0.0

    @property
    def mass(self) -> float:
        """Mass of the ceramic, kg."""
        return self.density * self.area * self.length

    @property
    def effect(self) -> str:
        """``33`` or ``31``."""
        return "33" if self.electrodes == "ends" else "31"

    @property
    def compliance_E(self) -> float:
        """s^E along the rod, m^2/N."""
        m = self.material
        return m.compliance_33E if self.electrodes == "ends" else m.compliance_11E

    @property
    def d(self) -> float:
        """d33 or d31, m/V."""
        return self.material.d33 if self.electrodes == "ends" else self.material.d31

    @property
    def coupling(self) -> float:
        """k33 or k31 = |d| / sqrt(s^E eps33^T)."""
        return abs(self.d) / math.sqrt(self.compliance_E * self.material.permittivity_33T)

    @property
    def permittivity_S(self) -> float:
        """nu0 = eps33^T - d^2 / s^E (eq. 9), F/m: the permittivity at constant strain."""
        return self.material.permittivity_33T - self.d**2 / self.compliance_E

    @property
    def electrode_gap(self) -> float:
        """Distance between the electrodes, m."""
        return self.length if self.electrodes == "ends" else self._rectangle()[1]

    @property
    def electrode_area(self) -> float:
        """Area of one electrode, m^2."""
        return self.area if self.electrodes == "ends" else self.length * self._rectangle()[0]

    @property
    def capacitance_clamped(self) -> float:
        """C0 = eps^S A_e / gap, F."""
        return self.permittivity_S * self.electrode_area / self.electrode_gap

    @property
    def capacitance_free(self) -> float:
        """C^T = eps^T A_e / gap, F."""
        return self.material.permittivity_33T * self.electrode_area / self.electrode_gap

    @property
    def output_point(self) -> float:
        return self.length if self.measurement_point is None else self.measurement_point
