"""Forced steady states continued in frequency or in voltage: the public solvers."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._frequency import keyword_arguments
from ..errors import PiezobeamError
from ._assemble import Observer, assemble
from .balance import Balance
from .continuation import Ending, Settings, trace
from .harmonics import with_harmonics
from .problems import FrequencyProblem, VoltageProblem

if TYPE_CHECKING:
    from .model import SteadyModel
    from .result import SteadyPath

__all__ = ["frequency_response", "voltage_response", "refine_state"]


def _number(name, value, *, positive=False, nonnegative=False):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise PiezobeamError(f"{name}: expected a finite number, got {value!r}")
    if positive and x <= 0:
        raise PiezobeamError(f"{name}: must be positive, got {x:g}")
    if nonnegative and x < 0:
        raise PiezobeamError(f"{name}: must not be negative, got {x:g}")
    return x


def _band(band_hz):
    try:
        lo, hi = band_hz
    except (TypeError, ValueError):
        raise PiezobeamError(f"band_hz: expected (low, high) in Hz, got {band_hz!r}") from None
    lo, hi = _number("band_hz[0]", lo, positive=True), _number("band_hz[1]", hi, positive=True)
    if hi <= lo:
        raise PiezobeamError(f"band_hz: the upper frequency {hi:g} Hz must exceed the lower {lo:g} Hz")
    return lo, hi


def _settings(settings, step, max_steps, tolerance):
    base = settings or Settings()
    changes = {k: v for k, v in (("step", step), ("max_steps", max_steps), ("tolerance", tolerance))
               if v is not None}
    return Settings(**{**base.__dict__, **changes})


def _homotopy_start(balance, omega, voltage, settings):
    """The state at (omega, voltage) continued in voltage from rest, or None."""
    x_end = balance.linear_solution(omega=omega, voltage=voltage)
    problem = VoltageProblem(balance, omega=omega, bounds=(0.0, voltage), x_scale=float(np.linalg.norm(x_end)),
                             parameter_scale=voltage)
    rest = balance.linear_solution(omega=omega, voltage=0.0)
    tr = trace(problem, np.append(rest, 0.0), start_value=0.0, settings=settings)
    return tr.points[-1][:-1] if tr.ending is Ending.COMPLETED else None


def _forced(problem, start, direction, guess, *, parameter, stability, settings, share_tolerance,
            bifurcations, fallback=None):
    observer = Observer(problem, stability)
    observe = observer if stability or bifurcations else None   # nothing to observe otherwise
    tr = trace(problem, guess, start_value=start, direction=direction, settings=settings, observe=observe)
    if tr.ending is Ending.START_FAILED and fallback is not None:
        x = fallback()
        if x is not None:
            tr = trace(problem, np.append(x, start), start_value=start, direction=direction, settings=settings,
                       observe=observe)
    return assemble(problem, tr, parameter=parameter, observer=observer, settings=settings,
                    share_tolerance=share_tolerance, stability=stability, locate_bifurcations=bifurcations)


@keyword_arguments()
def frequency_response(model: SteadyModel, *, voltage: float, band_hz: ArrayLike, harmonics: int | str = 5,
                       stability: bool = True, bifurcations: bool = True, reverse: bool = False,
                       amplitude_max_m: float | None = None, share_tolerance: float = 1e-3,
                       max_harmonics: int = 25, step: float | None = None, max_steps: int | None = None,
                       tolerance: float | None = None, settings: Settings | None = None) -> SteadyPath:
    """Periodic steady states of ``model`` continued in frequency through a band.

    Pseudo-arclength continuation of the multi-harmonic balance (harmonics 0..H, AFT, exact
    Jacobian), started from the linearised response at one end of the band (when Newton fails
    there, from a continuation in voltage from rest at that frequency); it passes folds and
    ends at the other end (or says where and why it stopped).  Only the branch connected to
    the start is followed: detached branches (isolas) are not found.

    Parameters
    ----------
    model : SteadyModel
    voltage : float
        Voltage amplitude U (V) of u(t) = U cos(Omega t).
    band_hz : (float, float)
        Lowest and highest excitation frequency, Hz.
    harmonics : int or "auto", default 5
        H; "auto" raises H (3, 5, 7, ...) until harmonic H's share is within ``share_tolerance``.
    stability : bool, default True
        Floquet exponents by Hill's method at every point.
    bifurcations : bool, default True
        Detect and locate folds, branch points, period doublings and Neimark-Sacker points.
    reverse : bool, default False
        Start at the upper end of the band and continue downwards.
    amplitude_max_m : float, optional
        Stop (status STOPPED) when harmonic 1 at the output exceeds this, m.
    share_tolerance : float, default 1e-3
        Largest acceptable RMS share of harmonic H.
    max_harmonics : int, default 25
        Upper limit of H for "auto".
    step, max_steps, tolerance : optional
        Override :class:`~piezobeam.mhb.continuation.Settings` fields.
    settings : Settings, optional

    Returns
    -------
    SteadyPath
        ``parameter == "frequency"``.

    Examples
    --------
    NLvib's Duffing oscillator, q'' + 0.1 q' + q + 0.1 q^3 = 0.18 cos(Omega t):

    >>> from piezobeam.mhb import PolynomialModel, frequency_response
    >>> duffing = PolynomialModel([[1.0]], [[0.1]], [[1.0]], [(0, 0.1, [3])], [(0, 0.18, [0])])
    >>> frf = frequency_response(duffing, voltage=1.0, band_hz=(0.5 / 6.283185307179586,
    ...                          1.6 / 6.283185307179586), harmonics=7)
    >>> frf.success, [b.kind for b in frf.bifurcations]
    (True, ['fold', 'fold'])
    """
    lo, hi = _band(band_hz)
    voltage = _number("voltage", voltage, nonnegative=True)
    settings = _settings(settings, step, max_steps, tolerance)

    def run(H):
        b = Balance(model, H)
        w_lo, w_hi = 2 * math.pi * lo, 2 * math.pi * hi
        start, direction = (w_hi, -1) if reverse else (w_lo, +1)
        x0 = b.linear_solution(omega=start, voltage=voltage)
        problem = FrequencyProblem(b, voltage=voltage, bounds=(w_lo, w_hi),
                                   x_scale=float(np.linalg.norm(x0)), parameter_scale=w_hi - w_lo,
                                   amplitude_limit=amplitude_max_m)
        return _forced(problem, start, direction, np.append(x0, start), parameter="frequency",
                       stability=stability, settings=settings, share_tolerance=share_tolerance,
                       bifurcations=bifurcations,
                       fallback=(lambda: _homotopy_start(b, start, voltage, settings)) if voltage > 0 else None)

    return with_harmonics(run, harmonics, max_harmonics)


@keyword_arguments()
def voltage_response(model: SteadyModel, *, frequency_hz: float, voltage_max: float, harmonics: int | str = 5,
                     voltage_min: float = 0.0, stability: bool = True, bifurcations: bool = True,
                     amplitude_max_m: float | None = None, share_tolerance: float = 1e-3,
                     max_harmonics: int = 25, step: float | None = None, max_steps: int | None = None,
                     tolerance: float | None = None, settings: Settings | None = None) -> SteadyPath:
    """Periodic steady states of ``model`` at one frequency, continued in voltage.

    Parameters
    ----------
    model : SteadyModel
    frequency_hz : float
        Excitation frequency Omega / 2 pi, Hz.
    voltage_max : float
        Highest voltage amplitude, V.
    voltage_min : float, default 0
        Start of the path, V.
    harmonics, stability, bifurcations, amplitude_max_m, share_tolerance, max_harmonics,
    step, max_steps, tolerance, settings
        As for :func:`frequency_response`.

    Returns
    -------
    SteadyPath
        ``parameter == "voltage"``; folds are turning points in voltage.
    """
    f = _number("frequency_hz", frequency_hz, positive=True)
    u_hi = _number("voltage_max", voltage_max, positive=True)
    u_lo = _number("voltage_min", voltage_min, nonnegative=True)
    if u_lo >= u_hi:
        raise PiezobeamError(f"voltage_min: must be below voltage_max ({u_hi:g} V), got {u_lo:g}")
    settings = _settings(settings, step, max_steps, tolerance)
    omega = 2 * math.pi * f

    def run(H):
        b = Balance(model, H)
        x_end = b.linear_solution(omega=omega, voltage=u_hi)
        problem = VoltageProblem(b, omega=omega, bounds=(u_lo, u_hi), x_scale=float(np.linalg.norm(x_end)),
                                 parameter_scale=u_hi - u_lo, amplitude_limit=amplitude_max_m)
        x0 = b.linear_solution(omega=omega, voltage=u_lo)
        return _forced(problem, u_lo, +1, np.append(x0, u_lo), parameter="voltage", stability=stability,
                       settings=settings, share_tolerance=share_tolerance, bifurcations=bifurcations)

    return with_harmonics(run, harmonics, max_harmonics)


@keyword_arguments(positional=2)
def refine_state(balance: Balance, x: ArrayLike, *, omega: float, voltage: float, stability: bool = False,
                 tolerance: float = 1e-10, max_iterations: int = 20):
    """Newton on the balance at fixed (Omega, U) from ``x``: the steady state nearby.

    Parameters
    ----------
    balance : Balance
    x : ndarray, shape (size,)
        The guess (e.g. interpolated between two path points).
    omega : float
        Omega, rad/s.
    voltage : float
        U, V.
    stability : bool
        Also return the state's Floquet exponents (Hill's method).
    tolerance : float
        Converged when the largest correction is below ``tolerance`` times the largest
        coefficient (relative to the state's scale, as the continuation's scaled unknowns), or
        when the corrections stall below 1000 times that (the round-off floor of an
        ill-conditioned model such as the finite elements).

    Returns
    -------
    (x, exponents) or None
        ``exponents`` (2n,) complex or None without ``stability``; None when Newton fails.
    """
    from .hill import floquet_exponents
    from .linalg import factor

    x = np.array(x, dtype=float)
    scale = max(float(np.max(np.abs(x))), 1e-300)
    prev = math.inf
    for _ in range(int(max_iterations)):
        R, J = balance._evaluate(x, omega, voltage, True)
        try:
            dx = factor(J).solve(-R)
        except np.linalg.LinAlgError:
            return None
        size = float(np.max(np.abs(dx))) / scale
        if not math.isfinite(size):
            return None
        x = x + dx
        if size < tolerance or (size < 1e3 * tolerance and size > 0.25 * prev):
            if not stability:
                return x, None
            J = balance.jacobian(x, omega=omega, voltage=voltage)
            return x, floquet_exponents(balance, J, omega=omega, x=x, voltage=voltage)
        prev = size
    return None
