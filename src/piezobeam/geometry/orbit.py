"""The periodic response by time integration for models the fixed-step integrator cannot carry.

The longitudinal inertia of the inextensible beam (q^2 q'' and q q'^2 terms) puts the
acceleration inside the force, which the compiled RK4 kernels of :mod:`piezobeam.integrate`
do not handle.  :func:`periodic_response` finds the steady state of any SteadyModel with the
engine's generic integrator instead:

1. the voltage is raised from rest to U at the excitation frequency by the multi-harmonic
   balance (:func:`piezobeam.mhb.voltage_response`): the state a slow voltage ramp reaches;
2. that state seeds Newton shooting on the time integration (:func:`piezobeam.mhb.periodic_orbit`),
   which converges to the exact periodic orbit of the equations of motion and gives its
   Floquet multipliers;
3. one period from the orbit gives the harmonics at the reporting point.

The harmonics of step 3 are the independent check of the balance of step 1 (docs/geometry.md).
Integrating from rest would need thousands of periods of an implicit-in-acceleration
integration for lightly damped beams; shooting needs a few.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes

__all__ = ["PeriodicResponse", "periodic_response"]


@dataclass(frozen=True, eq=False)
class PeriodicResponse(ResultMixin):
    """A periodic orbit of the time integration and its harmonics at the reporting point.

    Attributes
    ----------
    frequency_hz, voltage_v : float
    amplitude_m : float
        Fundamental (harmonic-1) amplitude at the point, m.
    peak_m : float
        Largest |w| at the point over the period, m.
    harmonics_m : ndarray, shape (H+1,)
        Amplitudes of harmonics 0..H at the point, m (0: the mean).
    balance_amplitude_m : float
        The seeding balance's fundamental amplitude, m.
    peak_strain : float
        Largest ceramic strain over the period (NaN without ceramic or model support).
    multipliers : ndarray of complex, shape (2n,)
        Floquet multipliers, by descending modulus.
    stable : bool
        All multipliers inside the unit circle.
    time_s, output_m : ndarray, shape (S+1,)
        One period at the point, s and m.
    success : bool
    message : str
    nfev : int
        Force evaluations of the final period's integration.
    balance_nfev, balance_steps : int
        Residual evaluations and continuation steps of the seeding balance (with ``nfev`` the
        ``counters``).
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when the final period's integration failed (property);
        :func:`periodic_response` raises when the balance or the shooting does not converge.
    """

    frequency_hz: float
    voltage_v: float
    amplitude_m: float
    peak_m: float
    harmonics_m: np.ndarray
    balance_amplitude_m: float
    peak_strain: float
    multipliers: np.ndarray
    stable: bool
    time_s: np.ndarray = field(repr=False)
    output_m: np.ndarray = field(repr=False)
    success: bool
    message: str
    nfev: int
    balance_nfev: int = 0
    balance_steps: int = 0

    _counters: ClassVar[tuple[str, ...]] = ("nfev", "balance_nfev", "balance_steps")

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (multipliers as moduli)."""
        return json_value({"frequency_hz": self.frequency_hz, "voltage_v": self.voltage_v,
                           "amplitude_m": self.amplitude_m, "peak_m": self.peak_m, "harmonics_m": self.harmonics_m,
                           "balance_amplitude_m": self.balance_amplitude_m, "peak_strain": self.peak_strain,
                           "multiplier_moduli": np.abs(self.multipliers), "stable": self.stable,
                           **self._core(), **self.counters})

    def plot(self, ax: Any = None) -> Any:
        """w at the point over the period (mm against ms); returns the Axes."""
        ax = new_axes(ax, (5.0, 3.4))
        ax.plot(self.time_s * 1e3, self.output_m * 1e3, "k-")
        ax.set_xlabel("time in the period (ms)")
        ax.set_ylabel("w at the point (mm)")
        ax.set_title(f"{self.frequency_hz:.5g} Hz, {self.voltage_v:g} V ({'stable' if self.stable else 'unstable'})",
                     fontsize=8)
        return ax


def periodic_response(model, *, frequency_hz: float, voltage: float, harmonics: int = 7,
                      samples_per_period: int = 128) -> PeriodicResponse:
    """The periodic steady state of ``model`` under U cos(Omega t) by balance-seeded shooting.

    Parameters
    ----------
    model : SteadyModel
        Any model of the engine, rate terms included.
    frequency_hz : float
        Excitation frequency, Hz.
    voltage : float
        Voltage amplitude U, V (> 0).
    harmonics : int, default 7
        Harmonics of the seeding balance and of the reported spectrum.
    samples_per_period : int, default 128

    Returns
    -------
    PeriodicResponse

    Raises
    ------
    PiezobeamError
        For a non-positive voltage or frequency, or when neither the balance nor the shooting
        converges (the message says which).
    """
    from ..mhb import orbit_start, periodic_orbit, simulate, voltage_response

    if not (np.isfinite(voltage) and voltage > 0):
        raise PiezobeamError(f"voltage: expected a positive amplitude in V, got {voltage!r}")
    if not (np.isfinite(frequency_hz) and frequency_hz > 0):
        raise PiezobeamError(f"frequency_hz: expected a positive frequency, got {frequency_hz!r}")
    path = voltage_response(model, frequency_hz=frequency_hz, voltage_max=voltage, harmonics=harmonics,
                            stability=False, bifurcations=False)
    if not path.success or not np.isclose(path.voltage_v[-1], voltage, rtol=1e-9):
        raise PiezobeamError(f"the balance did not reach {voltage:g} V at {frequency_hz:g} Hz: {path.message}")
    omega = 2 * np.pi * frequency_hz
    guess = orbit_start(path.coefficients[-1], omega=omega)
    state, multipliers = periodic_orbit(model, frequency_hz=frequency_hz, voltage=voltage, state=guess)
    run = simulate(model, frequency_hz=frequency_hz, voltage=voltage, periods=1, initial=state,
                   samples_per_period=samples_per_period, harmonics=harmonics)
    strain = model.peak_strain(run.q) if hasattr(model, "peak_strain") else np.array([np.nan])
    stable = bool(np.all(np.abs(multipliers) < 1.0))
    h = np.asarray(run.harmonics_m, dtype=float)
    return PeriodicResponse(
        frequency_hz=float(frequency_hz), voltage_v=float(voltage), amplitude_m=float(h[1]),
        peak_m=float(np.abs(run.output_m).max()), harmonics_m=h.copy(),
        balance_amplitude_m=float(path.amplitude_m[-1]), peak_strain=float(np.nanmax(strain)) if np.any(
            np.isfinite(strain)) else float("nan"),
        multipliers=np.asarray(multipliers).copy(), stable=stable, time_s=np.asarray(run.time_s, dtype=float).copy(),
        output_m=np.asarray(run.output_m, dtype=float).copy(), success=bool(run.success),
        message=f"periodic orbit by shooting from the balance ({'stable' if stable else 'unstable'}; "
                f"largest |multiplier| {abs(multipliers[0]):.6f}); {run.message}",
        nfev=int(run.nfev), balance_nfev=int(path.nfev), balance_steps=int(path.steps))
