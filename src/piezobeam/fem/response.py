"""Forced steady state of the non-linear FE model by Newmark time integration.

U(t) = U0 cos(Omega t) with a fixed number of steps per period; the steady-state test
is in :mod:`~piezobeam.fem.steady`.  The integration starts on the harmonic balance of
the Newmark scheme itself (:mod:`~piezobeam.fem.harmonic`), so it settles within a few
periods when that orbit is stable and drifts away when it is not.

Newmark's average-acceleration rule lowers every natural frequency by about
(omega_k dt)^2 / 12; near a lightly damped resonance that changes the amplitude by a
percent or so at 200 steps per period.  With ``richardson`` (the default) the run is
repeated with twice the steps and amplitudes are extrapolated to dt -> 0,
A = (4 A_{2N} - A_N) / 3.

The time-step error is estimated twice:

- a priori, in closed form, for the linearised model: the scheme responds at Omega as the
  continuous system does at Omega_hat = Omega (N/pi) tan(pi/N)
  (:func:`~piezobeam.fem.newmark.warped_frequency`), so the relative error of the reported
  amplitude is | |H(Omega_hat_N)| / |H(Omega)| - 1 | at the point, or of
  (4 |H(Omega_hat_2N)| - |H(Omega_hat_N)|) / 3 with the extrapolation (:func:`time_step_error`).
  A step for which it exceeds ``max_time_step_error`` is refused before integrating, with
  the number of steps that would do;
- a posteriori, with the extrapolation: the non-linear runs at N and 2N steps differ by
  rho times what the linear scheme predicts (|A_2N - A_N| against |H(Omega_hat_2N)| -
  |H(Omega_hat_N)|), and max(rho, 1) times the closed form estimates the error of the
  non-linear amplitude.  Above ``max_time_step_error`` the response has ``success`` False and
  a message saying so (its amplitudes are kept).

``time_step_error_m`` is the largest of that estimate (times the amplitude) and the change
made by the extrapolation, |A - A_{2N}| (the error of the finer run; conservative for A).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._frequency import keyword_arguments, to_hz
from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value
from ..system import PiezoBeam
from .harmonic import FEHarmonicBalance
from .linear import harmonic_response
from .model import FEModel, as_model
from .modes import fe_modes
from .newmark import warped_frequency
from .steady import Run, RunResult, initial_state

__all__ = ["FEResponse", "fe_response", "amplitude_curve", "time_step_error", "steps_for_error"]

MAX_STEPS = 1 << 16  # steps_for_error looks no further


@dataclass(frozen=True, eq=False)
class FEResponse(ResultMixin):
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
        False when the integration failed (amplitudes NaN) or when the time-step error
        estimated after the runs exceeds ``max_time_step_error`` (amplitudes kept); see
        ``message``.
    message : str
    history : ndarray, shape (periods of the last run,)
        Fundamental amplitude of every period, m.
    time, deflection : ndarray, shape (steps + 1,)
        The last period of the last run: t (s) and w(point, t) (m).
    input_energy, dissipated_energy : float
        Electrical work and dissipation (Rayleigh and the non-linear material damping) over
        that period, J (equal in a steady state).
    steps_per_period : int
        Steps of the last run.
    time_step_error_m : float
        Estimated error of ``amplitude_m`` due to the time step, m: the larger of the closed
        form for the linearised model and the change by the extrapolation (module docstring).
    start : FEHarmonicBalance or None
        The balance the last run started from.
    loss_energy : float
        The non-linear material damping's part of ``dissipated_energy``, J (0 without it).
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
    loss_energy: float = np.nan

    _counters = ("periods",)

    @property
    def status(self) -> Status:
        if not self.success:
            return Status.DIVERGED if not np.isfinite(self.amplitude_m) else Status.NOT_CONVERGED
        return Status.of(bool(self.settled), Status.NOT_CONVERGED)

    def to_dict(self) -> dict:
        """One point of ``fem response --json``: the fields of ``response`` (``voltage_v``,
        ``frequency_hz``, ``amplitude_m`` and ``peak_strain`` as one-element lists, ``stable``:
        ``[true]`` for a settled run, time integration only finding attractors, else
        ``[null]``) and ``peak_m``, ``harmonics``, ``settled``, ``periods``,
        ``time_step_error_m``, ``message``, ``success``, ``status``."""
        settled = bool(self.success and self.settled)
        return json_value({
            "voltage_v": self.voltage_v, "frequency_hz": self.frequency_hz, "amplitude_m": [self.amplitude_m],
            "stable": [True if settled else None], "peak_m": self.peak_m, "harmonics": self.harmonics,
            "peak_strain": [self.peak_strain], "settled": settled,
            "message": self.message if settled else f"{self.message}; stability not determined",
            "periods": self.periods, "time_step_error_m": self.time_step_error_m, "success": self.success,
            "status": self.status, "point_m": self.point})

    def plot(self, ax=None):
        """The last period's w(t) at the point; returns the matplotlib Axes."""
        from .plots import plot_deflection

        return plot_deflection(self, ax)

    def plot_overview(self, fig=None):
        """Last period's w(t) and the amplitude per period; returns the matplotlib Figure (new
        and pyplot-free when ``fig`` is omitted)."""
        from .plots import plot_response

        return plot_response(self, fig=fig)


@keyword_arguments()
def fe_response(system_or_model: PiezoBeam | FEModel, *, frequency_hz: float | None = None,
                omega: float | None = None, voltage: float, point: float | None = None,
                elements: int | None = None, periods: int = 200,
                steps_per_period: int = 200, richardson: bool = True, tol: float = 1e-4,
                settle_periods: int = 3, min_periods: int = 5, harmonics: int = 7,
                start: str | FEHarmonicBalance = "hb", max_time_step_error: float = 0.05) -> FEResponse:
    """Steady-state response of the non-linear FE model to U = voltage cos(2 pi f t).

    Lossy sections (``strain_damping_2``, ``rate_damping_3``) add the non-linear material
    damping to the integrated force (:mod:`~piezobeam.fem.damping`); ``loss_energy`` is its
    dissipation over the last period.

    Parameters
    ----------
    system_or_model : PiezoBeam or FEModel
        A system is meshed with ``elements`` (the paper's mesh by default).
    frequency_hz : float, keyword
        f, Hz; neither it nor ``omega``: the FE model's first natural frequency.
    omega : float, keyword
        2 pi f, rad/s (instead of ``frequency_hz``).
    voltage : float, keyword
        U0, V (>= 0).
    point : float, optional, keyword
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
    max_time_step_error : float
        Largest relative amplitude error due to the time step accepted (module docstring).

    Returns
    -------
    FEResponse

    Raises
    ------
    PiezobeamError
        Negative frequency or voltage, a point outside the beam, bad counts, and a time
        step so coarse that the closed-form estimate of its amplitude error exceeds
        ``max_time_step_error`` (the message gives the estimate and the steps needed).

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> r = fe_response(default_system(), frequency_hz=15.4, voltage=50.0)  # doctest: +SKIP
    >>> r.amplitude_m, r.settled                           # doctest: +SKIP
    (0.001103..., True)
    """
    model = as_model(system_or_model, elements)
    frequency = to_hz(omega, frequency_hz, required=False)
    if frequency is None:
        frequency = float(fe_modes(model, count=1).frequencies_hz[0])
    point = _validate(model, frequency, voltage, point, periods, steps_per_period)
    try:
        accepted = float(max_time_step_error)
    except (TypeError, ValueError):
        accepted = float("nan")
    if not (np.isfinite(accepted) and accepted > 0):
        raise PiezobeamError(f"max_time_step_error must be a positive number, got {max_time_step_error!r}")
    max_time_step_error = accepted
    omega = 2 * np.pi * frequency
    linear = _LinearScheme(model, omega, point, steps_per_period) if voltage > 0 else None
    estimate = 0.0 if linear is None else linear.error(richardson)
    if estimate > max_time_step_error:
        raise PiezobeamError(_too_coarse(model, frequency, point, steps_per_period, richardson, estimate,
                                         max_time_step_error))
    criterion = (periods, tol, settle_periods, min_periods)
    coarse, hb = _run(model, frequency, voltage, point, steps_per_period, harmonics, start, criterion)
    if not (richardson and coarse.success):
        out = _response(frequency, voltage, point, coarse, coarse, hb, richardson=False)
        return _with_time_step_error(out, estimate, estimate, max_time_step_error)
    fine, hb_fine = _run(model, frequency, voltage, point, 2 * steps_per_period, harmonics,
                         hb if hb is not None and hb.success else start, criterion)
    out = _response(frequency, voltage, point, coarse, fine, hb_fine, richardson=fine.success)
    if not fine.success or linear is None:
        return _with_time_step_error(out, estimate, estimate, max_time_step_error)
    # how much more the non-linear runs move between N and 2N steps than the linear scheme does
    moved = abs(abs(fine.coefficients[1]) - abs(coarse.coefficients[1])) / max(out.amplitude_m, 1e-300)
    ratio = moved / linear.change if linear.change > 0 else 1.0
    return _with_time_step_error(out, estimate, max(ratio, 1.0) * estimate, max_time_step_error)


class _LinearScheme:
    """The linearised model's amplitude at the point: exact, and as Newmark with N and 2N steps."""

    def __init__(self, model: FEModel, omega: float, point: float, steps: int):
        row = model.interpolation([point])[0]

        def amplitude(w):
            return abs(row @ harmonic_response(model, omega=float(w)))

        self.exact = amplitude(omega)
        self.coarse = amplitude(warped_frequency(omega=omega, steps_per_period=steps))
        self.fine = amplitude(warped_frequency(omega=omega, steps_per_period=2 * steps))

    def error(self, richardson: bool) -> float:
        """Relative error of the reported amplitude (extrapolated or not); 0 at a node."""
        if self.exact == 0:
            return 0.0
        a = (4 * self.fine - self.coarse) / 3 if richardson else self.coarse
        return abs(a / self.exact - 1)

    @property
    def change(self) -> float:
        """|A_2N - A_N| / A_exact."""
        return abs(self.fine - self.coarse) / self.exact if self.exact else 0.0


@keyword_arguments()
def time_step_error(model: FEModel, *, omega: float, point: float, steps_per_period: int,
                    richardson: bool = True) -> float:
    """Closed-form relative amplitude error due to the time step, linearised model.

    Parameters
    ----------
    model : FEModel
    omega : float
        Excitation frequency Omega, rad/s.
    point : float
        Output point x, m.
    steps_per_period : int
        N.
    richardson : bool
        Of the extrapolated amplitude (4 A_2N - A_N) / 3 rather than of A_N.

    Returns
    -------
    float
        | A / A_exact - 1 | with A the amplitude of the discrete steady state of the linear
        scheme at x (exactly the continuous one at the warped frequency, module docstring)
        and A_exact = |H(Omega)|; 0 where A_exact is 0 (a node of the response).
    """
    return _LinearScheme(model, omega, point, steps_per_period).error(richardson)


@keyword_arguments()
def steps_for_error(model: FEModel, *, omega: float, point: float, target: float,
                    richardson: bool = True, start: int = 8) -> int | None:
    """About the fewest steps per period (>= ``start``) from which the closed-form error stays below ``target``.

    The error is not monotone in N while the period error is comparable with the resonance
    bandwidth (the extrapolated amplitude can cross the exact one), so the search first
    doubles N until N and 2N are both below the target and the error falls from N to 2N
    (the asymptotic range, where it falls as N^-2, or N^-4 extrapolated), then walks down
    in steps of 10 % while the error stays below it.  None if MAX_STEPS steps are not enough.
    """
    def error(n):
        return time_step_error(model, omega=omega, point=point, steps_per_period=n, richardson=richardson)

    def ok(n):
        return error(n) <= target

    n = max(int(start), 3)
    while True:
        here, doubled = error(n), error(2 * n)
        if here <= target and doubled <= target and doubled <= here:
            break
        n *= 2
        if n > MAX_STEPS:
            return None
    while n > start:
        lower = max(int(start), int(n / 1.1))
        if lower == n or not ok(lower):
            break
        n = lower
    return n


def _too_coarse(model, frequency, point, steps, richardson, error, target) -> str:
    omega = 2 * np.pi * frequency
    shifted = float(warped_frequency(omega=omega, steps_per_period=steps)) / (2 * np.pi)
    need = steps_for_error(model, omega=omega, point=point, target=target, richardson=richardson, start=steps + 1)
    advice = (f"about {need} steps per period or more keep it below {100 * target:g} %" if need else
              f"no step count up to {MAX_STEPS} keeps it below {100 * target:g} %")
    how = "after the extrapolation to dt -> 0" if richardson else "without extrapolation"
    return (f"steps_per_period = {steps} is too coarse at {frequency:.6g} Hz: Newmark's period error "
            f"makes the scheme respond as the beam would at {shifted:.6g} Hz, an estimated amplitude "
            f"error of {100 * error:.3g} % {how} (closed form for the linearised model); {advice}")


def _with_time_step_error(r: FEResponse, linear: float, corrected: float, target: float) -> FEResponse:
    """The response with its time-step error estimates; failed if the corrected one is too large.

    ``linear`` is the closed-form relative error, ``corrected`` the same scaled by how much
    more the non-linear runs moved between N and 2N steps than the linear scheme does.
    ``time_step_error_m`` is the largest of these and the change by the extrapolation.
    """
    if not r.success:
        return r
    change = r.time_step_error_m if np.isfinite(r.time_step_error_m) else 0.0
    error = max(change, corrected * r.amplitude_m)
    if corrected > target:
        message = (f"time step too coarse for the non-linear response: the runs at {r.steps_per_period // 2} "
                   f"and {r.steps_per_period} steps differ {corrected / max(linear, 1e-300):.3g} times more than "
                   f"the linearised model predicts, an estimated amplitude error of {100 * corrected:.3g} % "
                   f"(more than {100 * target:g} %); use more steps per period ({r.message})")
        return replace(r, time_step_error_m=error, success=False, message=message)
    return replace(r, time_step_error_m=error)


@keyword_arguments()
def amplitude_curve(system_or_model, *, frequency_hz: float | None = None, omega: float | None = None,
                    voltages, point: float | None = None, elements: int | None = None, progress=None,
                    **options) -> list[FEResponse]:
    """:func:`fe_response` at each voltage, each balance starting from the previous one.

    The frequency is ``frequency_hz`` (Hz) or ``omega`` (rad/s), by keyword; neither: the FE
    model's first natural frequency.  ``progress``, if given, is called once per voltage.
    """
    model = as_model(system_or_model, elements)
    frequency = to_hz(omega, frequency_hz, required=False)
    if frequency is None:
        frequency = float(fe_modes(model, count=1).frequencies_hz[0])
    out, start = [], options.pop("start", "hb")
    for u in voltages:
        r = fe_response(model, frequency_hz=frequency, voltage=u, point=point, start=start, **options)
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
                      last.deflection, last.input_energy, last.dissipated_energy, last.steps, error, hb,
                      last.loss_energy)
