"""Slow linear frequency sweeps, up and down, each started from a steady state.

The excitation is U0 cos(theta(t)) with theta = 2 pi int f dt = 2 pi (f_a t + r t^2 / 2),
f running linearly from f_a to f_b at the rate r.  The sweep is integrated cycle by cycle
(theta advancing by 2 pi), N RK4 steps per cycle; over each cycle the fundamental is the
DFT of w against exp(-i theta), recorded against the instantaneous frequency at
mid-cycle.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._frequency import band_to_hz, keyword_arguments
from ..errors import PiezobeamError
from ..rom import ReducedModel
from . import _kernels as kern
from ._coefficients import Coefficients, pack
from ._setup import divergence_cap, output_shape
from ._setup import steps_per_period as _choose_steps
from .results import FrequencySweep, SweepCurve
from .steady import simulate

__all__ = ["sweep", "default_rate", "chirp_cycles"]

_CHUNKS = 50
MAX_CYCLES = 5_000_000


@keyword_arguments()
def sweep(model: ReducedModel, *, band_hz=None, omega_band=None, voltage: float, point: float | None = None,
          shape_values=None, periods: int | None = None, rate: float | None = None, steps_per_period: int | None = None,
          tol: float = 1e-6, settle_periods: int | None = None, initial=None,
          max_amplitude: float | None = None,
          progress: Callable[[int, int], None] | None = None) -> FrequencySweep:
    """Sweep the excitation frequency slowly up and down between ``f_start`` and ``f_stop``.

    Each direction starts from the steady state at its first frequency (found by
    :func:`simulate` from ``initial``), so on a multi-valued response the sweep up follows
    one branch and the sweep down the other until each ends in a jump.

    Parameters
    ----------
    model : ReducedModel
    band_hz : (float, float), keyword
        The frequency range, Hz (either order; the sweep up runs from the lower one).
    omega_band : (float, float), keyword
        The same in rad/s (instead of ``band_hz``).
    voltage : float, keyword
        U0, V (>= 0).
    point : float, keyword
        Output position x, m.
    shape_values : array_like, shape (n,), keyword
        Instead of ``point``: the shape values phi with w = phi @ p.
    periods : int, optional
        Excitation cycles per sweep.  Give ``periods`` or ``rate``, not both; default: the
        rate of :func:`default_rate`.
    rate : float, optional
        |df/dt|, Hz/s.
    steps_per_period : int, optional
        RK4 steps per cycle; default as in :func:`simulate` at the lower frequency.
    tol, settle_periods, initial
        Passed to :func:`simulate` for the two starting steady states (``periods``).
    max_amplitude : float, optional
        Divergence cap on every |p_k|; default as in :func:`simulate`.
    progress : callable, optional
        ``progress(cycles_done, cycles_total)`` between compiled chunks.

    Returns
    -------
    FrequencySweep

    Examples
    --------
    >>> from piezobeam.integrate.examples import single_mode
    >>> duffing = single_mode(d=0.1, eps1=0.1)  # p'' + 0.1 p' + p + 0.1 p^3 = U(t)
    >>> result = sweep(duffing, band_hz=(0.1, 0.3), voltage=0.3, point=0.0, periods=400)
    >>> result.up.amplitude_m.shape
    (400,)
    """
    phi, x = output_shape(model, point, shape_values)
    lo, hi = _frequency_range(band_to_hz(omega_band, band_hz))
    try:
        voltage = float(voltage)
    except (TypeError, ValueError):
        raise PiezobeamError(f"the voltage amplitude must be one number, got {voltage!r}") from None
    if not (math.isfinite(voltage) and voltage >= 0):
        raise PiezobeamError(f"the voltage amplitude must be finite and non-negative, got {voltage!r}")
    coef = pack(model)
    cycles, r = _cycles_and_rate(coef, lo, hi, periods, rate)
    n_steps = _choose_steps(coef, 2 * math.pi * np.linspace(lo, hi, 64), voltage, steps_per_period)
    starts = simulate(model, shape_values=phi, frequency_hz=np.array([lo, hi]), voltage=voltage, periods=settle_periods,
                      steps_per_period=n_steps, tol=tol, initial=initial, max_amplitude=max_amplitude)
    y = np.array(starts.final_state, dtype=float, order="C")  # a writable copy: results are read-only
    cap = divergence_cap(coef, voltage, y) if max_amplitude is None else float(max_amplitude)
    out = _integrate(coef, phi, voltage, lo, hi, r, cycles, n_steps, cap, starts, y, progress)
    return FrequencySweep(up=out[0], down=out[1], voltage=float(voltage), rate_hz_per_s=r,
                          periods=cycles, steps_per_period=n_steps, point=x, label=model.label)


@keyword_arguments()
def default_rate(coef: Coefficients, *, band_hz=None, omega_band=None) -> float:
    """A quasi-static rate, Hz/s: the half-power bandwidth per 10 time constants.

    The band is ``band_hz`` = (f_lo, f_hi) in Hz or ``omega_band`` in rad/s, by keyword.

    For the least damped linear mode with its frequency in [f_lo, f_hi] (else the one
    nearest to the range), bandwidth 2 sigma / 2 pi and time constant 1 / sigma give
    r = sigma^2 / (10 pi).
    """
    f_lo, f_hi = (float(v) for v in sorted(band_to_hz(omega_band, band_hz)))
    lam = coef.eigenvalues()
    lam = lam[lam.imag > 0]
    if lam.size == 0:
        raise PiezobeamError("the model has no oscillating linear mode; give the sweep rate")
    f = lam.imag / (2 * np.pi)
    inside = (f >= f_lo / 1.05) & (f <= f_hi * 1.05)
    pick = lam[inside] if np.any(inside) else lam[[np.argmin(np.minimum(abs(f - f_lo), abs(f - f_hi)))]]
    sigma = float(np.min(-pick.real))
    if sigma <= 0:
        raise PiezobeamError("the model is undamped near the sweep range; give the sweep rate")
    return sigma**2 / (10 * np.pi)


def _frequency_range(band) -> tuple[float, float]:
    if np.shape(band) != (2,):
        raise PiezobeamError(f"band_hz: expected two frequencies (start, stop), got {band!r}")
    f_start, f_stop = (float(f) for f in band)
    for name, f in (("band_hz[0]", f_start), ("band_hz[1]", f_stop)):
        if not (math.isfinite(f) and f > 0):
            raise PiezobeamError(f"{name} must be a finite positive frequency, got {f!r}")
    if f_start == f_stop:
        raise PiezobeamError(f"the sweep range is empty (f_start = f_stop = {f_start:g} Hz)")
    return float(min(f_start, f_stop)), float(max(f_start, f_stop))


def chirp_cycles(lo: float, hi: float, rate: float) -> float:
    """(hi^2 - lo^2) / (2 rate): the excitation cycles of a linear chirp from lo to hi Hz at
    ``rate`` Hz/s, and the same expression read backwards (a rate from a cycle count)."""
    return (hi * hi - lo * lo) / (2 * rate)


def _cycles_and_rate(coef, lo, hi, periods, rate) -> tuple[int, float]:
    """Cycle count C = (hi^2 - lo^2) / (2 r), rounded, and the exact rate it implies."""
    if periods is not None and rate is not None:
        raise PiezobeamError("give the sweep's periods or its rate, not both")
    if periods is None:
        if rate is None:
            rate = default_rate(coef, band_hz=(lo, hi))
        if not (math.isfinite(rate) and rate > 0):
            raise PiezobeamError(f"the sweep rate must be finite and positive, got {rate!r}")
        periods = max(1, round(chirp_cycles(lo, hi, rate)))
    if int(periods) != periods or periods < 1:
        raise PiezobeamError(f"the sweep's periods must be a positive integer, got {periods!r}")
    if periods > MAX_CYCLES:
        raise PiezobeamError(f"the sweep needs {periods} cycles (more than {MAX_CYCLES}); give a faster rate")
    return int(periods), chirp_cycles(lo, hi, periods)


def _integrate(coef, phi, voltage, lo, hi, r, cycles, n_steps, cap, starts, y, progress):
    u0 = np.full(2, float(voltage))
    f0 = np.array([lo, hi])
    rates = np.array([r, -r])
    done = np.zeros(2, np.int64)
    status = np.where(starts.success, kern.RUNNING, kern.NONFINITE).astype(np.int64)
    freq, amp, peak = (np.full((2, cycles), np.nan) for _ in range(3))
    chunk = cycles if progress is None else max(1, math.ceil(cycles / _CHUNKS))
    args = coef.kernel_args()
    limit = 0
    while limit < cycles and np.any(status == kern.RUNNING):
        limit = min(limit + chunk, cycles)
        kern.advance_sweep(args, phi, u0, f0, rates, int(n_steps), int(limit), float(cap), y, done,
                           status, freq, amp, peak)
        if progress is not None:
            progress(limit, cycles)
    return tuple(_curve(i, starts, done[i], status[i], freq[i], amp[i], peak[i], y[i], cap)
                 for i in range(2))


def _curve(i, starts, done, status, freq, amp, peak, y, cap) -> SweepCurve:
    direction = ("up", "down")[i]
    if not starts.success[i]:
        message = f"the starting steady state diverged: {starts.message[i]}"
    elif status == kern.RUNNING:
        message = f"sweep {direction} completed ({done} cycles)"
    elif status == kern.NONFINITE:
        message = f"sweep {direction} diverged in cycle {done + 1}: the state became non-finite"
    else:
        message = f"sweep {direction} diverged in cycle {done + 1}: a modal coordinate exceeded the cap {cap:.3g}"
    ok = status == kern.RUNNING and bool(starts.success[i])
    keep = slice(None) if ok else slice(0, int(done))
    return SweepCurve(frequency_hz=freq[keep].copy(), amplitude_m=amp[keep].copy(),
                      peak_m=peak[keep].copy(), success=ok, message=message,
                      start_settled=bool(starts.settled[i]),
                      final_state=y.copy() if ok else np.full_like(y, np.nan), direction=direction)
