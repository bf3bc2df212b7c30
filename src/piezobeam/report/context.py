"""What every step receives: the system, the grid settings, and shared caches.

The modal analysis and the Ritz tensors of a system are needed by several steps; the
:class:`Context` computes each once per report (per system and convention) and hands the
same object to every step that asks.  Steps never mutate what they receive.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..system import PiezoBeam, paper_to_consistent

__all__ = ["Settings", "Context", "PAPER_FIRST_FREQUENCY", "PAPER_LINEAR_EXCESS", "WEAK_FIELD_STRAIN"]

#: The measured first natural frequency of the paper's set-up, Hz (section 5).
PAPER_FIRST_FREQUENCY = 15.58

#: The largest difference between measured and linearly extrapolated amplitude that the paper
#: reports (section 1, Fig. 2), %.
PAPER_LINEAR_EXCESS = 200.0

#: The order of the largest strain at which the paper's weak-field law was characterised.  The
#: figures shade what is computed, not this number: where the section law is past its maximum
#: (:meth:`Context.section_peak_strain`, voltage-dependent).
WEAK_FIELD_STRAIN = 1.0e-4


@dataclass(frozen=True)
class Settings:
    """Grid sizes and integration lengths of the report.

    :meth:`full` is the study as reported; :meth:`reduced` shrinks grids, sweep lengths and
    tolerances (``--quick``, for CI) while every figure is still drawn.

    Attributes
    ----------
    n_modes : int
        Modes in the table of step 1 (and computed for every system).
    voltages : (float, float)
        Voltage range U0 of every amplitude-vs-voltage curve, V (the paper's amplifier: 100 V).
    n_voltages, n_frequencies, backbone_voltages, ti_voltages : int
        Points of the HB voltage grid, the HB frequency grid, the backbone and the
        time-integration / FE comparison (step 5).
    sweep_cases : tuple of (mode, U0, (lo, hi))
        Frequency responses of step 6: 0-based mode, voltage, band relative to omega_k.
    sweep_rate_factor : float
        Rate of each time-integration sweep relative to the quasi-static default
        (:func:`piezobeam.integrate.sweep.default_rate`); a fifth of it makes the sweeps'
        jumps agree with the HB jumps in direction and destination (tests/test_hb_path.py).
    sweep_periods : int
        Unused (kept for compatibility): the sweeps' length follows from their rate.
    steps_per_period : int
        RK4 steps per cycle of the sweeps.
    spectrum_modes, spectrum_voltage, patch_shift
        Step 7: shape functions, U0 (V) and the bottom patch's shift (m).
    convergence_voltage, convergence_modes, convergence_tol
        Step 9: U0 (V), the mode counts and the settling tolerance.
    fe_elements, fe_options
        Step 5: (patch, other) element counts (the paper's 3 and 10) and options of
        :func:`piezobeam.fem.amplitude_curve`.
    ti_tol : float
        Settling tolerance of the time integration in step 5.
    identify_points, identify_noise
        Step 8: points per synthetic curve and their relative noise.
    weak_field_strain : float
        The order of the largest strain the weak-field law was characterised at (quoted only;
        results are marked by where the section law peaks).
    """

    quick: bool = False
    n_modes: int = 5
    voltages: tuple[float, float] = (0.0, 100.0)
    n_voltages: int = 201
    n_frequencies: int = 401
    backbone_voltages: int = 41
    ti_voltages: int = 10
    sweep_cases: tuple = ((0, 100.0, (0.985, 1.005)), (1, 10.0, (0.97, 1.005)))
    sweep_rate_factor: float = 0.2
    sweep_periods: int = 20000
    steps_per_period: int = 64
    spectrum_modes: int = 2
    spectrum_voltage: float = 100.0
    patch_shift: float = 0.010
    convergence_voltage: float = 50.0
    convergence_modes: tuple[int, ...] = (1, 2, 3, 4)
    convergence_tol: float = 1e-6
    fe_elements: tuple[int, int] = (3, 10)
    fe_options: dict = field(default_factory=dict, hash=False, compare=False)
    ti_tol: float = 1e-6
    identify_points: int = 25
    identify_noise: float = 0.01
    weak_field_strain: float = WEAK_FIELD_STRAIN

    @classmethod
    def full(cls) -> Settings:
        return cls()

    @classmethod
    def reduced(cls) -> Settings:
        return cls(quick=True, n_voltages=41, n_frequencies=121, backbone_voltages=9, ti_voltages=4,
                   sweep_periods=4000, convergence_tol=1e-4, ti_tol=1e-4,
                   steps_per_period=48, fe_options={"periods": 60})

    @classmethod
    def choose(cls, quick: bool) -> Settings:
        return cls.reduced() if quick else cls.full()


class Context:
    """The system and settings of one report, with per-report caches.

    Parameters
    ----------
    system : PiezoBeam
        The set-up studied (its convention is the one its parameters belong to).
    settings : Settings
    """

    def __init__(self, system: PiezoBeam, settings: Settings):
        self.system = system
        self.settings = settings
        self._modes: dict = {}
        self._roms: dict = {}
        self._bundles: dict = {}

    @property
    def point(self) -> float:
        """The measurement point x, m."""
        return self.system.default_point

    def modes(self, system: PiezoBeam | None = None, count: int | None = None):
        """Exact modes of ``system`` (default: the report's), at least ``count`` of them."""
        from ..modal import exact_modes

        system = self.system if system is None else system
        count = self.settings.n_modes if count is None else count
        key = _modal_key(system)
        cached = self._modes.get(key)
        if cached is None or len(cached.omega) < count:
            cached = exact_modes(system, max(count, self.settings.n_modes))
            self._modes[key] = cached
        return cached

    def bare_modes(self, count: int | None = None):
        """Exact modes of the bare beam (the paper's comparison basis, section 5)."""
        return self.modes(self.system.without_patches(), count)

    def rom(self, system: PiezoBeam | None = None, modes=(0,), basis: str = "piezo"):
        """The Ritz model of ``system`` on ``modes`` (0-based) of the given basis."""
        from ..rom import reduced_model

        system = self.system if system is None else system
        key = (system, tuple(modes), basis)
        if key not in self._roms:
            n = max(modes) + 1
            modal = self.modes(system, n) if basis == "piezo" else self.modes(system.without_patches(), n)
            self._roms[key] = reduced_model(system, modes=tuple(modes), basis=basis, modal=modal)
        return self._roms[key]

    def mode_oscillator(self, system: PiezoBeam | None = None, mode: int = 0):
        """The single-mode bundle (:func:`piezobeam.hb.mode.mode_of_model`) of shape function
        ``mode`` (0-based) at the measurement point, from the cached Ritz model."""
        from ..hb.mode import mode_of_model

        system = self.system if system is None else system
        key = (system, mode)
        if key not in self._bundles:
            self._bundles[key] = mode_of_model(
                self.rom(system, modes=(mode,)), self.point, mode=mode,
                natural_frequency_hz=float(self.modes(system, mode + 1).frequencies_hz[mode]),
                convention=system.convention)
        return self._bundles[key]

    def oscillator(self, system: PiezoBeam | None = None, mode: int = 0):
        """The single-mode oscillator (eq. 26) of shape function ``mode`` (0-based)."""
        return self.mode_oscillator(system, mode).oscillator

    def is_driven(self, system: PiezoBeam | None = None, mode: int = 0) -> bool:
        """Whether the voltage drives mode ``mode`` at all: its modal forcing f_k is not zero
        (a layout can cancel it, e.g. patches placed symmetrically on an antisymmetric mode)."""
        f = [abs(self.oscillator(system, k).f) for k in range(max(2, mode + 1))]
        return f[mode] > 1e-9 * max(f)

    def shape_at_point(self, system: PiezoBeam | None = None, mode: int = 0) -> float:
        """Phi_k at the measurement point: the factor from p_k to the deflection there."""
        return self.mode_oscillator(system, mode).shape_at_point

    def strain_per_unit_p(self, system: PiezoBeam | None = None, mode: int = 0) -> float:
        """Peak ceramic strain per unit modal amplitude of shape function ``mode``."""
        return self.mode_oscillator(system, mode).strain_per_unit_p

    def steady_states(self, system: PiezoBeam | None = None, mode: int = 0, *, omega=None, voltage=None):
        """All single-harmonic steady states (section 4.3) of mode ``mode`` at (omega, voltage),
        each with its peak strain and whether the section law is past its maximum there."""
        from ..hb import harmonic_balance

        system = self.system if system is None else system
        return harmonic_balance(self.oscillator(system, mode), omega=omega, voltage=voltage,
                                shape_at_point=self.shape_at_point(system, mode),
                                strain_per_unit_p=self.strain_per_unit_p(system, mode),
                                section_limit=lambda u: self.section_peak_strain(system, u))

    def section_peak_strain(self, system: PiezoBeam | None = None, voltage=0.0):
        """Peak ceramic strain at which the patched section's moment-curvature law peaks at
        voltage amplitude U0 (:func:`piezobeam.system.section.moment_peak_strain`); inf if never."""
        from ..system.section import moment_peak_strain

        system = self.system if system is None else system
        u = np.asarray(voltage, float)
        out = np.array([moment_peak_strain(system, float(v)) for v in u.ravel()]).reshape(u.shape)
        return float(out) if out.ndim == 0 else out

    def amplitude_limit(self, system: PiezoBeam | None = None, mode: int = 0, voltage=0.0):
        """Amplitude at the measurement point (m) at which a single-mode state of ``mode`` puts
        the section law past its maximum, at voltage amplitude ``voltage`` (V; array allowed)."""
        per_p = self.strain_per_unit_p(system, mode)
        limit = self.section_peak_strain(system, voltage)
        if not np.isfinite(per_p) or per_p <= 0:
            return np.full(np.shape(limit), np.inf) if np.ndim(limit) else float("inf")
        return limit / per_p * abs(self.shape_at_point(system, mode))

    @cached_property
    def is_paper_setup(self) -> bool:
        """Whether the system is the paper's beam and patches (its linear data), so that the
        paper's measurements (15.58 Hz, ...) apply to it."""
        from ..system import default_system

        try:
            return _modal_key(self.system) == _modal_key(default_system())
        except Exception:  # noqa: BLE001 - a system that cannot be compared is not the paper's
            return False

    @cached_property
    def paper_reading(self) -> PiezoBeam:
        """The system's parameters read under the paper's printed convention."""
        return self.system.with_convention("paper")

    @cached_property
    def consistent_reading(self) -> PiezoBeam:
        """The same parameter values read under the consistent derivation."""
        return self.system.with_convention("consistent")

    @cached_property
    def converted(self) -> PiezoBeam:
        """The paper-convention parameters expressed for the consistent model (SPEC.md)."""
        system = self.paper_reading
        active = {p.material for p in system.patches}
        mats = [paper_to_consistent(m) for m in system.materials if m.name in active]
        return replace(system.with_materials(*mats), convention="consistent")


def _modal_key(system: PiezoBeam):
    """Short-circuit modes depend on the linear data only, not on the non-linear law."""
    linear = tuple(replace(m, youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0)
                   for m in system.materials)
    return replace(system, materials=linear, convention="consistent")
