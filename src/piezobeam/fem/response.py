"""Forced steady state of the non-linear FE model by Newmark time integration.

U(t) = U0 cos(Omega t) with a fixed number of steps per period; the steady-state test
is in :mod:`~piezobeam.fem.steady`.  The integration starts on the harmonic balance of
the Newmark scheme itself (:mod:`~piezobeam.fem.harmonic`), so it settles within a few
periods when that orbit is stable and drifts away when it is not.

Newmark's average-acceleration rule lowers every natural frequency by about
(omega_k dt)^2 / 12; near a lightly damped resonance that changes the amplitude by a
percent or so at 200 steps per period.  With ``richardson`` (the default) the run is
repeated with twice the steps and amplitudes are extrapolated to dt -> 0,
A = (4 A_{2N} - A_N) / 3; the change is reported as ``time_step_error_m``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import PiezobeamError
from ..system import PiezoBeam
from .harmonic import FEHarmonicBalance
from .model import FEModel, as_model
from .modes import fe_modes
from .steady import Run, RunResult, initial_state

__all__ = ["FEResponse", "fe_response", "amplitude_curve"]


@dataclass(frozen=True, eq=False)
class FEResponse:
    """Steady-state response at one frequency and voltage.

    Attributes
    ----------
    frequency_hz, voltage_v, point : float
        Excitation frequency (Hz), amplitude U0 (V), output point x (m).
    amplitude_m : float
        Amplitude of the fundamental of w(point, t), m.
    peak_m : float
        max |w(point, t)| over a period, m.
    harmonics : dict
        {"1": A1, "2": A2, "3": A3}: amplitudes of the harmonics, m.
    phase_rad : float
        Phase of the fundamental: w ~ A cos(Omega t + phase).
    peak_strain : float
        Largest |S| reached in the piezoceramic over the last period.
    settled : bool
        The steady-state criterion was met (by both runs with ``richardson``).
    periods : int
        Periods integrated (both runs).
    success : bool
        False when the integration failed (see ``message``); amplitudes are NaN then.
    message : str
    history : ndarray, shape (periods of the last run,)
        Fundamental amplitude of every period, m.
    time, deflection : ndarray, shape (steps + 1,)
        The last period of the last run: t (s) and w(point, t) (m).
    input_energy, dissipated_energy : float
        Electrical work and Rayleigh dissipation over that period, J (equal in a steady state).
    steps_per_period : int
        Steps of the last run.
    time_step_error_m : float
        Change of the amplitude by the extrapolation to dt -> 0 (NaN without it), m.
    start : FEHarmonicBalance or None
        The balance the last run started from.
    """

    frequency_hz: float
    voltage_v: float
    point: float
    amplitude_m: float
    peak_m: float
    harmonics: dict
    phase_rad: float
    peak_strain: float
    settled: bool
    periods: int
    success: bool
    message: str
    history: np.ndarray = field(repr=False)
    time: np.ndarray = field(repr=False)
    deflection: np.ndarray = field(repr=False)
    input_energy: float = np.nan
    dissipated_energy: float = np.nan
    steps_per_period: int = 0
    time_step_error_m: float = np.nan
    start: FEHarmonicBalance | None = field(default=None, repr=False)

    def plot(self, axes=None):
        """Last period's w(t) and the amplitude per period; returns the matplotlib Figure."""
        from .plots import plot_response

        return plot_response(self, axes=axes)


def fe_response(system_or_model: PiezoBeam | FEModel, frequency: float | None, voltage: float,
                point: float | None = None, *, elements: int | None = None, periods: int = 200,
                steps_per_period: int = 200, richardson: bool = True, tol: float = 1e-4,
                settle_periods: int = 3, min_periods: int = 5, harmonics: int = 7,
                start: str | FEHarmonicBalance = "hb") -> FEResponse:
    """Steady-state response of the non-linear FE model to U = voltage cos(2 pi f t).

    Parameters
    ----------
    system_or_model : PiezoBeam or FEModel
        A system is meshed with ``elements`` (the paper's mesh by default).
    frequency : float or None
        f, Hz; None for the FE model's first natural frequency.
    voltage : float
        U0, V (>= 0).
    point : float, optional
        Output point x, m; the system's measurement point by default.
    periods : int
        Most periods to integrate (per run).
    steps_per_period : int
        Newmark steps per period N.
    richardson : bool
        Repeat with 2N steps and extrapolate to dt -> 0 (module docstring).
    tol, settle_periods, min_periods
        Steady-state criterion (:mod:`~piezobeam.fem.steady`).
    harmonics : int
        Harmonics of the balance that starts the integration.
    start : {'hb', 'linear', 'rest'} or FEHarmonicBalance
        Initial state: the harmonic balance of the Newmark scheme, its linear response,
        rest, or a balance to start the balance from.

    Returns
    -------
    FEResponse

    Raises
    ------
    PiezobeamError
        Negative frequency or voltage, a point outside the beam, bad counts.

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> r = fe_response(default_system(), 15.4, 50.0)      # doctest: +SKIP
    >>> r.amplitude_m, r.settled                           # doctest: +SKIP
    (0.001103..., True)
    """
    model = as_model(system_or_model, elements)
    if frequency is None:
        frequency = float(fe_modes(model, count=1).frequencies_hz[0])
    point = _validate(model, frequency, voltage, point, periods, steps_per_period)
    criterion = (periods, tol, settle_periods, min_periods)
    coarse, hb = _run(model, frequency, voltage, point, steps_per_period, harmonics, start, criterion)
    if not (richardson and coarse.success):
        return _response(frequency, voltage, point, coarse, coarse, hb, richardson=False)
    fine, hb_fine = _run(model, frequency, voltage, point, 2 * steps_per_period, harmonics,
                         hb if hb is not None and hb.success else start, criterion)
    return _response(frequency, voltage, point, coarse, fine, hb_fine, richardson=fine.success)


def amplitude_curve(system_or_model, frequency: float | None, voltages, point: float | None = None,
                    *, elements: int | None = None, progress=None, **options) -> list[FEResponse]:
    """:func:`fe_response` at each voltage, each balance starting from the previous one.

    ``progress``, if given, is called once per voltage.
    """
    model = as_model(system_or_model, elements)
    if frequency is None:
        frequency = float(fe_modes(model, count=1).frequencies_hz[0])
    out, start = [], options.pop("start", "hb")
    for u in voltages:
        r = fe_response(model, frequency, u, point, start=start, **options)
        out.append(r)
        if r.start is not None and r.start.success:
            start = r.start
        if progress is not None:
            progress()
    return out


def _validate(model, frequency, voltage, point, periods, steps) -> float:
    """The output point (the system's by default) once every argument is checked."""
    if not (np.isfinite(frequency) and frequency > 0):
        raise PiezobeamError(f"the excitation frequency must be positive, got {frequency!r} Hz")
    if not (np.isfinite(voltage) and voltage >= 0):
        raise PiezobeamError(f"the voltage amplitude must not be negative, got {voltage!r} V")
    system = model.system
    point = system.check_point(system.default_point if point is None else point, "point")
    if np.ndim(point) != 0:
        raise PiezobeamError(f"point: expected one position in m, got {np.size(point)}")
    if isinstance(periods, bool) or int(periods) != periods or periods < 1:
        raise PiezobeamError(f"periods must be a positive integer, got {periods!r}")
    if isinstance(steps, bool) or int(steps) != steps or steps < 8:
        raise PiezobeamError(f"steps per period must be an integer of at least 8, got {steps!r}")
    return float(point)


def _run(model, frequency, voltage, point, steps, harmonics, start, criterion):
    omega = 2 * np.pi * frequency
    hb, q, v, a = initial_state(model, omega, voltage, 2 * np.pi / omega / steps, steps, harmonics, start)
    return Run(model, omega, voltage, point, steps)(q, v, a, *criterion), hb


def _response(frequency, voltage, point, coarse: RunResult, fine: RunResult, hb, richardson: bool):
    last = fine if richardson else coarse
    if not last.success:
        nan = float("nan")
        return FEResponse(frequency, voltage, point, nan, nan, {"1": nan, "2": nan, "3": nan}, nan,
                          nan, False, coarse.periods + (fine.periods if fine is not coarse else 0),
                          False, last.message, last.history, last.time, last.deflection,
                          steps_per_period=last.steps, start=hb)
    amps = np.abs(last.coefficients[:4])
    peak = float(np.max(np.abs(last.deflection)))
    error = np.nan
    if richardson:
        amps = np.maximum((4 * amps - np.abs(coarse.coefficients[:4])) / 3, 0.0)
        peak = (4 * peak - float(np.max(np.abs(coarse.deflection)))) / 3
        error = float(abs(amps[1] - abs(last.coefficients[1])))
    settled = coarse.settled and last.settled
    periods = coarse.periods + (last.periods if richardson else 0)
    message = last.message if not richardson else (
        f"{'settled' if settled else 'not settled'}: {coarse.periods} periods at {coarse.steps} "
        f"steps and {last.periods} at {last.steps}, extrapolated to dt -> 0")
    return FEResponse(frequency, voltage, point, float(amps[1]), peak,
                      {str(h): float(amps[h]) for h in (1, 2, 3)}, float(np.angle(last.coefficients[1])),
                      last.peak_strain, settled, periods, True, message, last.history, last.time,
                      last.deflection, last.input_energy, last.dissipated_energy, last.steps, error, hb)
