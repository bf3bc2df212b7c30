"""The resonance peak a slow sweep reaches, fast and vectorised over voltages.

Each side of the response curve (below and above the resonance) is stable at small
amplitude; a sweep approaching the resonance on that side climbs it until the side's first
fold (a vertical tangent, where it jumps) or, without a fold, up to the top where the sides
merge.  The peak is the higher of the two climbs.  It equals the peak of the grid-walked
sweep paths of :mod:`piezobeam.hb.path` (tests/test_hb_path.py) at a fraction of the cost,
which is what the identification of backbone curves needs.
"""

from __future__ import annotations

import numpy as np

from .balance import amplitude_terms
from .folds import coupling_zero, top_omega2, top_quartic
from .frf import _sides, has_nonlinear_damping, scanned_tops, top_w

__all__ = ["reachable_peak", "reachable_peaks", "resonance_top"]


def reachable_peak(osc, voltage):
    """The resonance peak a slow sweep reaches from far outside the resonance, fast.

    Each side of the response curve (below and above the resonance, parametrised by the
    amplitude, :func:`~piezobeam.hb.frf.response_curve`) is stable at small amplitude; a
    sweep approaching the resonance on that side climbs it until the side's first fold (a
    vertical tangent, where it jumps) or, without a fold, up to the top where the sides
    merge.  The peak is the higher of the two climbs.  This is the peak of
    :func:`resonance_peaks` on a wide band, except where a jump lands higher than both
    climbs (a landing, which a sweep of finite rate passes while still ringing).

    Parameters
    ----------
    osc : SingleModeOscillator
    voltage : array_like, shape (V,)
        U0, V.

    Returns
    -------
    amplitude : ndarray, shape (V,)
        A, units of p (0 at U0 = 0; NaN where the curve has no top and no fold).
    omega : ndarray, shape (V,)
        Omega of the peak, rad/s.
    """
    amplitude, omega, *_ = reachable_peaks(osc, voltage)
    return amplitude, omega


def reachable_peaks(osc, voltage):
    """:func:`reachable_peak` with what lies behind it, at each voltage (vectorised).

    Returns
    -------
    amplitude, omega : ndarray, shape (V,)
        The peak, as :func:`reachable_peak`.
    sweep : ndarray of str, shape (V,)
        'up' where the climb from below the resonance reaches it, 'down' from above.
    kind : ndarray of str, shape (V,)
        'top' or 'fold'.
    top_amplitude, top_omega : ndarray, shape (V,)
        The first top of the response curve (where its sides merge); it is unreachable
        where ``kind`` is 'fold' and it lies higher than the peak.
    """
    from .folds import _fold_function

    U = np.atleast_1d(np.asarray(voltage, float))
    w0 = osc.natural_omega
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        linear = np.asarray(osc.linear_amplitude(omega=w0, voltage=U), float)
        x_lo = (1e-4 * linear) ** 2
        top = _first_top(osc, U)
        x_hi = np.where(np.isfinite(top), top * (1 - 1e-9), (10 * linear) ** 2)
        t = np.linspace(0.0, 1.0, _CLIMB_POINTS)
        X = x_lo[:, None] * (x_hi / x_lo)[:, None] ** t[None, :]
        crossing = coupling_zero(osc)
        best_x = np.full(U.size, np.nan)
        best_w = np.full(U.size, np.nan)
        sweep = np.full(U.size, "", dtype=object)
        kind = np.full(U.size, "", dtype=object)
        for side in (0, 1):
            w = _branch(osc, U[:, None], X, side)
            values = _fold_function(osc, U[:, None], X, omega_squared=w)
            xf, wf = _first_fold(osc, U, X, omega_squared=w, values=values, crossing=crossing)
            w_top = top_w(osc, top)
            xs = np.where(np.isfinite(xf), xf, top)
            ws = np.where(np.isfinite(xf), wf, w_top)
            better = np.isfinite(xs) & np.isfinite(ws) & ~(xs <= best_x)
            best_x, best_w = np.where(better, xs, best_x), np.where(better, ws, best_w)
            sweep[better] = ("up", "down")[side]
            kind[better] = np.where(np.isfinite(xf), "fold", "top")[better]
        top_omega = np.sqrt(top_w(osc, top))
    zero = (U == 0) | (osc.f == 0 and osc.g == 0)
    amplitude = np.where(zero, 0.0, np.sqrt(best_x))
    omega = np.where(zero, w0, np.sqrt(best_w))
    kind[zero] = "top"
    sweep[zero] = ""
    return (amplitude, omega, sweep.astype(str), kind.astype(str),
            np.where(zero, 0.0, np.sqrt(top)), np.where(zero, w0, top_omega))


_CLIMB_POINTS = 600


def _first_top(osc, U):
    """X of the first top (the sides of the curve merge) at each voltage, NaN if none.

    The smallest positive root of the top quartic (:func:`~piezobeam.hb.folds.top_quartic`)
    at which the curve exists, by batched companion matrices.
    """
    from .roots import positive_real_roots

    if has_nonlinear_damping(osc):
        roots = _padded([scanned_tops(osc, u, _top_range(osc, u)) for u in U])
    else:
        roots = positive_real_roots(*top_quartic(osc, U))
    exists = np.isfinite(_sides(osc, U[:, None], roots)).any(axis=0)
    roots = np.where(exists, roots, np.nan)
    return np.array([r[np.isfinite(r)].min() if np.isfinite(r).any() else np.nan for r in roots])


def resonance_top(osc, voltage):
    """The top of the frequency response nearest the linear resonance, at each voltage.

    The top is where the two sides of the response curve merge (dA/dOmega = 0 with both
    balance equations holding): a root X = A^2 of the quartic
    d^2 X Q^2 kappa / m - d^4 X P^2 / (4 m^2) - U0^2 Q^4 = 0
    (:func:`~piezobeam.hb.folds.top_quartic`) with Omega^2 = kappa / m - d^2 P^2 / (2 m^2 Q^2)
    > 0.  Softening also has a stationary point far below resonance, where kappa -> 0; the
    root whose frequency lies nearest the linear natural frequency is taken.  Unlike
    :func:`reachable_peak` this ignores folds: it is the top whether or not a sweep gets there.

    Parameters
    ----------
    osc : SingleModeOscillator
        The coefficients of eq. (26).
    voltage : array_like, shape (V,)
        Voltage amplitudes U0, V.

    Returns
    -------
    amplitude : ndarray, shape (V,)
        A, units of p (0 at U0 = 0; NaN where the response has no top, e.g. a runaway branch).
    omega : ndarray, shape (V,)
        Omega of the top, rad/s.
    """
    from .roots import positive_real_roots

    U = np.atleast_1d(np.asarray(voltage, dtype=float))
    if has_nonlinear_damping(osc):
        X = _padded([scanned_tops(osc, u, _top_range(osc, u)) for u in U])
        w2 = top_w(osc, X)
    else:
        X = positive_real_roots(*top_quartic(osc, U))
        w2 = top_omega2(osc, X)
    X = np.where(np.isfinite(w2) & (w2 > 0), X, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        distance = np.where(np.isfinite(X), np.abs(np.log(w2 * osc.m / osc.c)), np.inf)
    pick = np.argmin(distance, axis=1)[:, None]
    have = np.isfinite(distance).any(axis=1)
    amplitude = np.where(have, np.sqrt(np.take_along_axis(np.nan_to_num(X), pick, axis=1)[:, 0]), np.nan)
    omega = np.where(have, np.sqrt(np.abs(np.take_along_axis(np.nan_to_num(w2), pick, axis=1)[:, 0])), np.nan)
    zero = U == 0
    return np.where(zero, 0.0, amplitude), np.where(zero, np.sqrt(osc.c / osc.m), omega)


def _top_range(osc, voltage):
    """X range searched for tops with non-linear damping: (1e-4 A_lin)^2 .. (10 A_lin)^2, A_lin
    the linear amplitude at the natural frequency (the damping only lowers it)."""
    if voltage == 0:
        return (1.0, 2.0)
    linear = float(osc.linear_amplitude(omega=osc.natural_omega, voltage=voltage))
    return ((1e-4 * linear) ** 2, (10 * linear) ** 2)


def _padded(rows):
    """Ragged 1-d arrays as one NaN-padded array, shape (len(rows), max length or 1)."""
    width = max([1] + [len(r) for r in rows])
    out = np.full((len(rows), width), np.nan)
    for i, r in enumerate(rows):
        out[i, :len(r)] = r
    return out


def _first_fold(osc, U, X, *, omega_squared, values, crossing, steps=8, trust=2e-2):
    """(X, w) of the first sign change of the fold function along each row, Newton-polished
    on (F, dF/dX) = 0; NaN where there is none.  A bracket holding the crossing point (where
    the fold function vanishes without a fold) is skipped."""
    from .folds import _fold_residual

    ok = np.isfinite(values[:, :-1]) & np.isfinite(values[:, 1:])
    change = ok & (np.sign(values[:, :-1]) * np.sign(values[:, 1:]) < 0)
    if np.isfinite(crossing):
        change &= ~((X[:, :-1] * (1 - 1e-9) <= crossing) & (crossing <= X[:, 1:] * (1 + 1e-9)))
    has = change.any(axis=1)
    i = np.argmax(change, axis=1)
    rows = np.arange(U.size)
    a, b = X[rows, i], X[rows, i + 1]
    va, vb = values[rows, i], values[rows, i + 1]
    x = a - va * (b - a) / (vb - va)
    wa, wb = omega_squared[rows, i], omega_squared[rows, i + 1]
    y = wa + (x - a) * (wb - wa) / (b - a)
    for _ in range(steps):
        r = _fold_residual(osc, U, x, omega_squared=y).real
        hx, hy = 1e-20 * np.abs(x), 1e-20 * np.abs(y)
        jx = _fold_residual(osc, U, x + 1j * hx, omega_squared=y).imag / hx
        jy = _fold_residual(osc, U, x, omega_squared=y + 1j * hy).imag / hy
        det = jx[0] * jy[1] - jy[0] * jx[1]
        dx = (-r[0] * jy[1] + r[1] * jy[0]) / det
        dy = (-jx[0] * r[1] + jx[1] * r[0]) / det
        fine = np.isfinite(dx) & np.isfinite(dy) & (np.abs(dx) <= trust * np.abs(x)) & (np.abs(dy) <= trust * np.abs(y))
        x, y = np.where(fine, x + dx, x), np.where(fine, y + dy, y)
    return np.where(has, x, np.nan), np.where(has, y, np.nan)


def _branch(osc, voltage, X, side):
    """Omega^2 along the smooth branch that is side ``side`` at small amplitude.

    Where the coupling P = f + 3/4 g A^2 changes sign the two sides of
    :func:`~piezobeam.hb.frf._sides` (ordered by frequency) touch and swap: the branch
    continues on the other one.
    """
    w = _sides(osc, voltage, X)
    flipped = amplitude_terms(osc, np.asarray(X))[0] * osc.f < 0
    return np.where(flipped, w[1 - side], w[side])
