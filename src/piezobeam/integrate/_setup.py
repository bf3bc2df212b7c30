"""Input checks and the numerical choices shared by :func:`simulate` and :func:`sweep`.

Step size
    Classical RK4 with a fixed number N of steps per excitation period T = 2 pi / Omega,
    common to a batch.  N is the larger of

    * the accuracy bound.  Measured on linear oscillators (and checked in the tests), RK4's
      relative error in a mode's steady response at frequency nu is about
      (omega_j h)^2 (nu h)^2 S_j(nu) / 120, with S_j = omega_j^2 / |omega_j^2 - nu^2 +
      2 i sigma_j nu| the amplification (Q_j = omega_j / (2 sigma_j) at resonance, 1 when
      quasi-static).  N is the smallest multiple of 8 (at least ``MIN_STEPS``) keeping
      this below ``ACCURACY`` (1e-6) for every linear mode j and every run at nu = Omega,
      and at the superharmonics nu = 2 Omega, 3 Omega that fall within +/- 30 % of
      omega_j (``RESONANCE_BAND``, where a softening or hardening branch may resonate);
      within that band S_j is taken as Q_j (at most ``MAX_Q``).
      The paper's one-mode model at its resonance (Q = 540) gets 296 steps.  Tests check
      the fourth order and this bound by step halving;
    * the stability bound: |lambda|_max h <= ``STABILITY_LIMIT`` for the fastest linear
      eigenvalue lambda of the first-order system, the stiffness taken at the extremes of
      the parametric term, K -/+ U0 G1.  RK4's stability interval on the imaginary axis
      is 2.83; the margin leaves room for stiffening by the non-linear terms.  The
      non-linear damping adds its linearised rate at the amplitude scale
      (:func:`damping_rate`): a strong one makes the decay, not the oscillation, the
      fastest rate (RK4's interval on the negative real axis is 2.79).

Divergence cap
    A run is stopped as divergent when a modal coordinate exceeds ``CAP_FACTOR`` times
    the larger of the linear resonant envelope (the sum of each linear mode's resonant
    peak at the largest voltage of the batch) and the initial state; the cap is infinite
    for an undamped, forced model (then only inf / NaN count as divergence).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..errors import PiezobeamError
from ..hb.balance import damping_slope
from ..rom import ReducedModel
from ._coefficients import Coefficients

__all__ = ["ACCURACY", "MIN_STEPS", "MAX_Q", "RESONANCE_BAND", "STABILITY_LIMIT", "CAP_FACTOR", "output_shape",
           "excitation", "steps_per_period", "damping_rate", "default_periods", "divergence_cap",
           "initial_states"]

ACCURACY = 1e-6
MIN_STEPS = 64
MAX_Q = 1e4
RESONANCE_BAND = 0.3
HARMONICS_RESOLVED = 3
STABILITY_LIMIT = 1.0
CAP_FACTOR = 1e3
MAX_STEPS = 1 << 20
MAX_AUTO_PERIODS = 200_000


def output_shape(model: ReducedModel, point=None, shape_values=None) -> tuple[np.ndarray, float | None]:
    """phi, shape (n,), with w = phi @ p; and x (m) if the output was given as a position.

    Exactly one of ``point`` (a position x on the beam, m: phi = shape_values([x])[:, 0])
    and ``shape_values`` (phi itself, shape (n,)) is given; a point is always one number,
    whatever the model size, so its meaning never depends on an array's dimension.
    """
    n = model.n
    if (point is None) == (shape_values is None):
        raise PiezobeamError("give the output as point= (a position, m) or shape_values= "
                             f"({n} numbers, w = phi @ p), exactly one")
    if point is not None:
        try:
            arr = np.asarray(point, dtype=float)
        except (TypeError, ValueError):
            raise PiezobeamError(f"point: expected one position in m, got {point!r:.60}") from None
        if arr.ndim != 0:
            raise PiezobeamError(f"point: expected one position in m, got an array of shape {arr.shape} "
                                 "(shape values go in shape_values=)")
        x = float(arr)
        if not math.isfinite(x):
            raise PiezobeamError(f"the output point must be a finite position, got {point!r}")
        try:
            phi = np.asarray(model.shape_values(np.array([x])), dtype=float)[:, 0]
        except (ValueError, IndexError) as err:
            raise PiezobeamError(f"cannot evaluate the shape functions at x = {x:g} m ({err})") from None
    else:
        x = None
        try:
            phi = np.asarray(shape_values, dtype=float)
        except (TypeError, ValueError):
            raise PiezobeamError(f"shape_values: expected {n} numbers, got {shape_values!r:.60}") from None
    if phi.shape != (n,) or not np.all(np.isfinite(phi)):
        raise PiezobeamError(f"the output shape values must be {n} finite numbers, got {phi!r}")
    return np.array(phi, dtype=float, order="C"), x


def excitation(frequency_hz, voltage) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast and check frequencies (Hz, > 0) and voltage amplitudes (V, >= 0)."""
    f = _numbers(frequency_hz, "frequency_hz")
    u = _numbers(voltage, "voltage")
    bad_f = ~np.isfinite(f) | (f <= 0)
    if np.any(bad_f):
        raise PiezobeamError(f"excitation frequencies must be finite and positive, got {_show(f[bad_f])}")
    bad_u = ~np.isfinite(u) | (u < 0)
    if np.any(bad_u):
        raise PiezobeamError(f"voltage amplitudes must be finite and non-negative, got {_show(u[bad_u])}")
    try:
        f, u = np.broadcast_arrays(f, u)
    except ValueError:
        raise PiezobeamError(
            f"frequency_hz (shape {f.shape}) and voltage (shape {u.shape}) do not broadcast") from None
    if f.size == 0:
        raise PiezobeamError("no runs: frequency_hz and voltage are empty")
    return f, u


def _numbers(value, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name} must be numbers, got {value!r}") from None


def _show(bad: np.ndarray) -> str:
    return np.array2string(bad.ravel()[:5], precision=4)


def steps_per_period(coef: Coefficients, omega, voltage_max: float,
                     requested: int | None = None, initial=None) -> int:
    """Steps per excitation period for a batch at circular frequencies ``omega`` (rad/s).

    See the module docstring for the accuracy and stability bounds; ``initial`` (states
    (p, p'), shape (..., 2n)) enters the non-linear damping's amplitude scale.

    Raises
    ------
    PiezobeamError
        If ``requested`` is below the stability bound or not an integer >= 8.
    """
    omega = np.unique(np.asarray(omega, dtype=float))
    rate = coef.max_rate(voltage_max) + damping_rate(coef, omega, voltage_max, initial)
    stable = math.ceil(2.0 * math.pi * rate / (omega.min() * STABILITY_LIMIT))
    if requested is None:
        steps = 8 * math.ceil(max(MIN_STEPS, _accurate_steps(coef, omega), stable) / 8)
        if steps > MAX_STEPS:
            raise PiezobeamError(
                f"the fastest mode ({rate / (2 * math.pi):.4g} Hz) needs {steps} steps per excitation "
                f"period at {omega.min() / (2 * math.pi):.4g} Hz; use fewer modes or a higher frequency")
        return steps
    if int(requested) != requested or requested < 8:
        raise PiezobeamError(f"steps_per_period must be an integer >= 8, got {requested!r}")
    if requested * 2.5 < stable * STABILITY_LIMIT:
        raise PiezobeamError(
            f"steps_per_period={requested} is unstable for the fastest mode "
            f"({rate / (2 * math.pi):.4g} Hz, |lambda| h > 2.5); use at least {stable}")
    return int(requested)


def damping_rate(coef: Coefficients, omega, voltage_max: float, initial=None) -> float:
    """Bound on the |lambda| the non-linear damping adds, 1/s (0 without it).

    The rate Jacobian of M^-1 (C2[p, p, p'] + C3[p', p', p']) bounded by its row sums at
    the amplitude scale: each coordinate at the smaller of its linear response
    |b_j| U0 / |k_j - nu^2| over nu = Omega .. 3 Omega and its resonant peak limited by the
    non-linear damping (the root of A (d_j w_j + e_j A^2) = |b_j| U0, e_j = w_j (mu2_j / 4
    + 3/4 mu3_j w_j^2), the balance of docs/damping.md on the diagonal), or its initial
    value if larger; velocities at that amplitude times max(Omega, w_j).
    """
    rate_cubic, idx = coef.rate_cubic, coef.rate_index
    if rate_cubic is None or idx is None or rate_cubic.size == 0 or not np.any(rate_cubic):
        return 0.0
    n = coef.n
    omega = np.asarray(omega, dtype=float)
    k, d = np.diag(coef.stiffness), np.diag(coef.damping)
    w = np.sqrt(np.maximum(k, 0.0))
    nu = np.concatenate([omega, HARMONICS_RESOLVED * omega])
    forced = np.abs(coef.forcing) * voltage_max
    with np.errstate(divide="ignore", invalid="ignore"):
        detuned = forced / np.min(np.abs(k[:, None] - nu[None, :] ** 2), axis=1)
    mu2, mu3 = np.zeros(n), np.zeros(n)
    for m, (a, b, c) in enumerate(idx):
        for j in range(n):
            if sorted((a, b, c)) == [j, j, n + j]:
                mu2[j] += rate_cubic[j, m]
            elif a == b == c == n + j:
                mu3[j] += rate_cubic[j, m]
    e = damping_slope(SimpleNamespace(mu2=np.abs(mu2), mu3=np.abs(mu3)), omega=w)
    peak = np.array([_cubic_amplitude(e[j], d[j] * w[j], forced[j]) for j in range(n)])
    P = np.nan_to_num(np.fmin(detuned, peak), nan=0.0, posinf=0.0)
    V = P * np.maximum(omega.max(), w)
    if initial is not None:
        y0 = np.abs(np.asarray(initial, dtype=float)).reshape(-1, 2 * n)
        P, V = np.maximum(P, y0[:, :n].max(axis=0)), np.maximum(V, y0[:, n:].max(axis=0))
    scale = np.concatenate([P, V])
    derivative = np.zeros(idx.shape[0])
    for m, factors in enumerate(idx):
        for i, f in enumerate(factors):
            if f >= n:  # d/dp' of this factor: the product of the other two
                derivative[m] += np.prod(scale[np.delete(factors, i)])
    return float(np.max(np.abs(rate_cubic) @ derivative))


def _cubic_amplitude(e: float, linear: float, forced: float) -> float:
    """The positive root of A (linear + e A^2) = forced (inf when nothing bounds it)."""
    if forced == 0:
        return 0.0
    if e <= 0:
        return forced / linear if linear > 0 else math.inf
    roots = np.roots([e, 0.0, linear, -forced])
    return float(max(r.real for r in roots if abs(r.imag) <= 1e-9 * abs(r) and r.real > 0))


def _accurate_steps(coef: Coefficients, omega: np.ndarray) -> float:
    """N with (omega_j h)^2 (nu h)^2 S_j(nu) / 120 <= ACCURACY for all modes, runs, nu = k Omega."""
    lam = coef.eigenvalues()
    lam = lam[lam.imag >= 0]
    w = np.abs(lam)[None, None, :]
    sigma = np.maximum(-lam.real, 0.0)[None, None, :]
    nu = omega[:, None, None] * np.arange(1, HARMONICS_RESOLVED + 1)[None, :, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        quality = np.minimum(w / (2.0 * sigma), MAX_Q)
        gain = np.minimum(w**2 / np.abs(w**2 - nu**2 + 2j * sigma * nu), MAX_Q)
    resonant = np.abs(nu - w) <= RESONANCE_BAND * w
    gain = np.where(resonant, np.maximum(gain, quality), gain)
    gain[:, 1:] = np.where(resonant[:, 1:], gain[:, 1:], 0.0)  # harmonics count where they resonate
    need = (w / omega[:, None, None]) ** 2 * (nu / omega[:, None, None]) ** 2 * gain / (120.0 * ACCURACY)
    return 2.0 * math.pi * float(np.nanmax(need)) ** 0.25


def default_periods(coef: Coefficients, frequency_hz_max: float, tol: float, window: int) -> int:
    """Period limit from the slowest linear decay: 2 (ln(1/tol) + 5) time constants."""
    sigma = coef.slowest_decay()
    if sigma <= 0:
        return 10_000
    tau_periods = frequency_hz_max / sigma
    periods = math.ceil(2.0 * (math.log(1.0 / tol) + 5.0) * tau_periods)
    return int(min(max(periods, 20 * (window + 1)), MAX_AUTO_PERIODS))


def divergence_cap(coef: Coefficients, voltage_max: float, y0: np.ndarray) -> float:
    """Largest admissible |p_k| (see the module docstring); 1e300 stands for no cap."""
    envelope = coef.linear_modal_peak(voltage_max) if voltage_max > 0 else 0.0
    n = coef.n
    scale = max(envelope, float(np.max(np.abs(y0[..., :n]), initial=0.0)))
    if not math.isfinite(scale) or scale == 0.0:
        return 1e300
    return min(CAP_FACTOR * scale, 1e300)


def initial_states(initial, n: int, f: np.ndarray, u: np.ndarray):
    """Initial states (p, p') at t = 0, shape (R, 2n), and f, u broadcast to the R runs.

    ``initial`` is None (rest), an array of shape (..., n) (displacements, at rest) or
    (..., 2n), or a result with a ``final_state``; its leading axes broadcast with those
    of the frequencies and voltages.
    """
    if initial is None:
        return np.zeros((f.size, 2 * n)), f, u
    y = np.asarray(getattr(initial, "final_state", initial), dtype=float)
    if y.shape[-1:] == (n,):
        y = np.concatenate([y, np.zeros_like(y)], axis=-1)
    if y.shape[-1:] != (2 * n,):
        raise PiezobeamError(f"initial state must end in {n} (p) or {2 * n} (p, p') values, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise PiezobeamError("initial state contains non-finite values")
    try:
        shape = np.broadcast_shapes(f.shape, y.shape[:-1])
    except ValueError:
        raise PiezobeamError(f"initial state of shape {y.shape} does not broadcast with the runs {f.shape}") from None
    y = np.broadcast_to(y, shape + (2 * n,)).reshape(-1, 2 * n)
    return np.array(y, dtype=float, order="C"), np.broadcast_to(f, shape), np.broadcast_to(u, shape)
