"""Steady states by time integration at fixed excitation, batched over runs."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._frequency import keyword_arguments, to_hz
from ..errors import PiezobeamError
from ..mhb.fourier import period_phasors
from ..rom import ReducedModel
from . import _kernels as kern
from ._coefficients import pack
from ._setup import default_periods, divergence_cap, excitation, initial_states, output_shape
from ._setup import steps_per_period as _choose_steps
from .results import SteadyStateSimulation

__all__ = ["simulate"]

_CHUNKS = 50
_FIRST_CHUNK = 256      # periods of the first compiled call; later calls double it ...
_MOST_CHUNK = 1 << 16   # ... up to this, so that an interrupt is seen within seconds


@keyword_arguments()
def simulate(model: ReducedModel, *, frequency_hz=None, omega=None, voltage, point: float | None = None,
             shape_values=None, periods: int | None = None,
             steps_per_period: int | None = None, tol: float | None = 1e-6, window: int = 5,
             initial=None, harmonics: int = 10, spectrum_periods: int = 1, atol: float = 1e-15,
             max_amplitude: float | None = None,
             progress: Callable[[int, int], None] | None = None) -> SteadyStateSimulation:
    """Integrate ``model`` under U(t) = U0 cos(Omega t) until the response is periodic.

    All runs (the broadcast of ``frequency_hz`` and ``voltage``) are integrated by one
    compiled, parallel call.  After every period the fundamental phasor c_k of w at the
    output point is taken by a DFT over that period; a run has settled once
    max_(j=1..window) |c_k - c_(k-j)| <= tol max(|c_k|, atol).  The spectrum is then the
    DFT over the settled period and the ``spectrum_periods - 1`` periods after it.

    Parameters
    ----------
    model : ReducedModel
    frequency_hz : array_like, keyword
        Excitation frequencies Omega / 2 pi, Hz (> 0); or give ``omega``.
    omega : array_like, keyword
        Excitation circular frequencies Omega, rad/s (instead of ``frequency_hz``).
    voltage : array_like, keyword
        Voltage amplitudes U0, V (>= 0).  The runs are the broadcast of the frequency,
        ``voltage`` and the leading axes of ``initial``.
    point : float, keyword
        Output position x, m (always one number).
    shape_values : array_like, shape (n,), keyword
        Instead of ``point``: the shape values phi with w = phi @ p.
    periods : int, optional
        Exactly this many periods per run when given with ``tol=None`` (no settling test);
        otherwise the most periods to integrate per run.  Default: 2 (ln(1/tol) + 5) time constants of the
        slowest linear mode (at most 200 000 periods, 10 000 if undamped).
    steps_per_period : int, optional
        RK4 steps per period; default from accuracy and stability (docs/time-integration.md).
    tol : float or None
        Relative tolerance on the change of the fundamental phasor.  None: no settling
        test; every run integrates exactly ``periods`` periods (``settled`` is False and the
        message says so), e.g. to compare states at a fixed time.
    window : int
        Number of past periods the current phasor is compared with.
    initial : array_like or SteadyStateSimulation, optional
        State at t = 0: shape (..., n) (p, at rest) or (..., 2n) (p, p'); or a previous
        result (its ``final_state``).  Default: rest.
    harmonics : int
        Highest multiple H of Omega reported in ``harmonics``.
    spectrum_periods : int
        Settled periods the spectrum is taken over (>= 1, <= window + 1).
    atol : float
        Absolute floor of |c_k| (units of w) in the relative change, so that a run whose
        response vanishes (U0 = 0 from rest) settles.
    max_amplitude : float, optional
        Divergence cap on every |p_k|; default 1e3 times the linear resonant envelope.
    progress : callable, optional
        Called as ``progress(periods_done, periods_total)`` between compiled chunks.

    Returns
    -------
    SteadyStateSimulation

    Raises
    ------
    PiezobeamError
        For invalid input (non-positive or non-finite frequency, negative voltage, bad
        options).  Divergence is reported per run (``success`` False, ``message``).

    Examples
    --------
    >>> from piezobeam.integrate.examples import single_mode
    >>> duffing = single_mode(d=0.1, eps1=0.1)  # p'' + 0.1 p' + p + 0.1 p^3 = U(t)
    >>> result = simulate(duffing, omega=1.0, voltage=[0.05, 0.1], point=0.0)
    >>> bool(result.settled.all())
    True
    """
    fixed = tol is None
    if fixed and periods is None:
        raise PiezobeamError("tol=None integrates a fixed number of periods: give periods=")
    _check_options(1e-6 if fixed else tol, window, harmonics, spectrum_periods, atol)
    phi, x = output_shape(model, point, shape_values)
    f, u = excitation(to_hz(omega, frequency_hz), voltage)
    y, f, u = initial_states(initial, model.n, f, u)
    shape = f.shape
    coef = pack(model)
    omega = np.ascontiguousarray(2.0 * np.pi * f.ravel())
    u0 = np.ascontiguousarray(u.ravel(), dtype=float)
    n_steps = _choose_steps(coef, omega, float(u0.max()), steps_per_period, initial=y)
    if 2 * harmonics >= n_steps:
        raise PiezobeamError(f"harmonics={harmonics} needs more than {2 * harmonics} steps per period")
    max_periods = _period_limit(periods, coef, float(f.max()), 1e-6 if fixed else tol, window)
    cap = _cap(max_amplitude, coef, float(u0.max()), y)
    state = _State.allocate(y, n_steps, window, spectrum_periods)
    # a negative tolerance is never met: the kernel then runs every run to max_periods
    _run(coef, phi, u0, omega, n_steps, max_periods, window, -1.0 if fixed else tol, atol, cap,
         spectrum_periods, state, progress)
    return _result(model, phi, x, f, u, shape, n_steps, tol, window, harmonics, cap, state)


def _check_options(tol, window, harmonics, spectrum_periods, atol) -> None:
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise PiezobeamError(f"tol must lie in (0, 1), got {tol!r}")
    if int(window) != window or window < 1:
        raise PiezobeamError(f"window must be a positive integer, got {window!r}")
    if int(harmonics) != harmonics or harmonics < 1:
        raise PiezobeamError(f"harmonics must be a positive integer, got {harmonics!r}")
    if int(spectrum_periods) != spectrum_periods or not 1 <= spectrum_periods <= window + 1:
        raise PiezobeamError(f"spectrum_periods must be an integer in 1..{window + 1}, got {spectrum_periods!r}")
    if not (math.isfinite(atol) and atol >= 0):
        raise PiezobeamError(f"atol must be finite and non-negative, got {atol!r}")


def _period_limit(periods, coef, f_max, tol, window) -> int:
    if periods is None:
        return default_periods(coef, f_max, tol, window)
    if int(periods) != periods or periods < window + 1:
        raise PiezobeamError(f"periods must be an integer of at least window + 1 = {window + 1}, got {periods!r}")
    return int(periods)


def _cap(max_amplitude, coef, u_max, y) -> float:
    if max_amplitude is None:
        return divergence_cap(coef, u_max, y)
    if not (max_amplitude > 0):
        raise PiezobeamError(f"max_amplitude must be positive, got {max_amplitude!r}")
    return float(min(max_amplitude, 1e300))


class _State:
    """The arrays the compiled kernel advances (see ``advance_steady``)."""

    y: np.ndarray
    periods: np.ndarray
    status: np.ndarray
    extra: np.ndarray
    rel: np.ndarray
    ring: np.ndarray
    wring: np.ndarray
    last_state: np.ndarray
    history: np.ndarray

    def __init__(self, **arrays):
        self.__dict__.update(arrays)

    @classmethod
    def allocate(cls, y, n_steps, window, spectrum_periods):
        runs, dof = y.shape
        return cls(
            y=y.copy(), periods=np.zeros(runs, np.int64),
            status=np.full(runs, kern.RUNNING, np.int64), extra=np.zeros(runs, np.int64),
            rel=np.full(runs, np.inf), ring=np.zeros((runs, window + 1, 2)),
            wring=np.zeros((runs, spectrum_periods, n_steps)),
            last_state=np.zeros((runs, n_steps, dof)),
            history=np.full((runs, 0), np.nan))

    def reserve(self, periods: int) -> None:
        """Room in ``history`` for ``periods`` periods (grown by doubling: memory follows use)."""
        have = self.history.shape[1]
        if have >= periods:
            return
        grown = np.full((self.history.shape[0], max(periods, 2 * have)), np.nan)
        grown[:, :have] = self.history
        self.history = grown


def _trig_table(n_steps: int) -> np.ndarray:
    angle = np.pi * np.arange(2 * n_steps + 1) / n_steps
    return np.ascontiguousarray(np.stack([np.cos(angle), np.sin(angle)]))


def _run(coef, phi, u0, omega, n_steps, max_periods, window, tol, atol, cap, spectrum_periods,
         s: _State, progress) -> None:
    trig = _trig_table(n_steps)
    args = coef.kernel_args()
    limit = 0
    total = max_periods + spectrum_periods - 1
    chunk = _FIRST_CHUNK
    if progress is not None:
        chunk = min(chunk, max(1, math.ceil(total / _CHUNKS)))
    # scalars cast so that the compiled signature never changes (one cached specialisation)
    fixed = (int(n_steps), int(max_periods), int(window + 1), int(window), float(tol), float(atol),
             float(cap), int(spectrum_periods - 1), trig)
    while np.any(s.status < 0):
        limit = min(limit + chunk, total)
        chunk = min(2 * chunk, _MOST_CHUNK)
        if progress is not None:
            chunk = min(chunk, max(1, math.ceil(total / _CHUNKS)))
        s.reserve(min(limit, total) + spectrum_periods)
        kern.advance_steady(args, phi, u0, omega, fixed[0], int(limit), *fixed[1:],
                            s.y, s.periods, s.status, s.extra, s.rel, s.ring, s.wring,
                            s.last_state, s.history)
        if progress is not None:
            progress(limit, total)


def _spectrum(s: _State, harmonics: int) -> np.ndarray:
    """Complex amplitudes of multiples 0..H of Omega, averaged over the stored periods."""
    dft = period_phasors(s.wring, axis=-1)[..., : harmonics + 1]
    used = np.minimum(s.periods, s.wring.shape[1])
    valid = np.arange(s.wring.shape[1])[None, :] < used[:, None]
    weights = valid / np.maximum(used, 1)[:, None]
    return np.einsum("rs,rsh->rh", weights, dft)


_MESSAGES = {
    kern.SETTLED: "settled after {k} periods (relative change {rel:.2g} <= {tol:g})",
    kern.UNSETTLED: "not settled after {k} periods (relative change {rel:.2g} > {tol:g})",
    "fixed": "integrated {k} periods (a fixed count, no settling test; relative change {rel:.2g})",
    kern.NONFINITE: "diverged in period {k1}: the state became non-finite",
    kern.RUNAWAY: "diverged in period {k1}: a modal coordinate exceeded the cap {cap:.3g}",
}


def _result(model, phi, x, f, u, shape, n_steps, tol, window, harmonics, cap, s: _State):
    n = model.n
    failed = s.status >= kern.NONFINITE
    spec = _spectrum(s, harmonics)
    spec[failed] = np.nan
    last = s.last_state.copy()
    last[failed] = np.nan
    w_last = last[..., :n] @ phi
    period = 1.0 / f.ravel()
    start = (s.periods - 1) * period
    time = start[:, None] + period[:, None] * np.arange(n_steps)[None, :] / n_steps
    strain = _peak_strain(model, last[..., :n])
    def key(st):
        return "fixed" if tol is None and st == kern.UNSETTLED else int(st)

    messages = np.array([_MESSAGES[key(st)].format(k=int(k), k1=int(k) + 1, rel=float(r), tol=tol, cap=cap)
                         for st, k, r in zip(s.status, s.periods, s.rel)], dtype=object)
    final = s.y.copy()
    final[failed] = np.nan
    history = _history(s)

    def runs(a, tail=()):
        return np.asarray(a).reshape(shape + tail)

    return SteadyStateSimulation(
        frequency_hz=runs(f.ravel().copy()), voltage=runs(u.ravel().astype(float)),
        amplitude_m=runs(np.abs(spec[:, 1])), phase_rad=runs(np.angle(spec[:, 1])),
        peak_m=runs(np.max(np.abs(w_last), axis=-1)),
        harmonics=runs(np.abs(spec), (harmonics + 1,)), peak_strain=runs(strain),
        periods_used=runs(s.periods.copy()), settled=runs(s.status == kern.SETTLED),
        success=runs(~failed), relative_change=runs(s.rel.copy()),
        message=runs(messages), time=runs(time, (n_steps,)), displacement_m=runs(w_last, (n_steps,)),
        modal_coordinates=runs(last[..., :n], (n_steps, n)),
        modal_velocities=runs(last[..., n:], (n_steps, n)), final_state=runs(final, (2 * n,)),
        amplitude_history_m=runs(history, history.shape[1:]), steps_per_period=n_steps,
        tolerance=float("nan") if tol is None else tol, window=window, point=x, shape_at_point=phi, label=model.label)


def _history(s: _State) -> np.ndarray:
    """The fundamental amplitude after each period, shape (R, most periods integrated)."""
    used = int(s.periods.max(initial=0))
    return s.history[:, :used].copy()


def _peak_strain(model: ReducedModel, p: np.ndarray) -> np.ndarray:
    """max over the last period of the model's peak ceramic strain, shape (R,)."""
    if model.strain_sampler is None:
        return np.full(p.shape[0], np.nan)
    out = np.full(p.shape[0], np.nan)
    ok = np.all(np.isfinite(p), axis=(1, 2))
    if np.any(ok):
        out[ok] = np.max(np.asarray(model.peak_strain(p[ok])), axis=-1)
    return out
