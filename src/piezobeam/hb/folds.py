"""The fold and top equations of the frequency response, polished on polynomials.

The response curve of :mod:`piezobeam.hb.frf` is F(w, X) = X Q^2 (kappa - m w)^2
+ d^2 w X P^2 - P^2 Q^2 = 0 (w = Omega^2, X = A^2).  A fold (vertical tangent) solves
(F, dF/dX) = 0 and a top (where the two frequencies of the curve merge) the quartic of
:func:`top_function`.  Locating them on the square-root form of the curve loses about 1e-10
to cancellation; here they are refined on the polynomials themselves, and the fold's
sensitivity to the coefficients follows by implicit differentiation.  The functions only
read the attributes m, d, c, eps1, f, g (and mu2, mu3 of the non-linear damping, whose d_eq
= d + X (mu2/4 + 3/4 mu3 w) replaces d in F) of the oscillator, so complex steps go through.
The closed top quartic (:func:`top_quartic`) holds for a constant d only.  Omega^2 is passed
by keyword, ``omega_squared`` ((rad/s)^2), like every frequency.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from .balance import amplitude_slopes, amplitude_terms, curve_function, damping_law, damping_of

__all__ = ["fold_sensitivity", "top_sensitivity"]


def _pq(osc, voltage, X):
    """P, Q (times U0) and kappa at X (:func:`~piezobeam.hb.balance.amplitude_terms`)."""
    P, Q, kappa = amplitude_terms(osc, X)
    return voltage * P, voltage * Q, kappa


def coupling_zero(osc):
    """X = A^2 where P = f + 3/4 g X vanishes (NaN if it never does for X > 0).

    There the two sides of the response curve touch and swap, and the fold function vanishes
    without a vertical tangent: no fold lies there.
    """
    return -osc.f / amplitude_slopes(osc)[0] if osc.g * osc.f < 0 else float("nan")


def _fold_function(osc, voltage, X, *, omega_squared):
    """dF/dX at (w, X), divided by Q^2; zero at a vertical tangent of A(Omega)."""
    w = omega_squared
    P, Q, kappa = _pq(osc, voltage, X)
    dP, dQ, dL = amplitude_slopes(osc)
    dP, dQ = dP * voltage, dQ * voltage
    L = kappa - osc.m * w
    d, d_x = damping_of(osc, X, omega_squared=w)
    fx = (Q**2 * L**2 + 2 * X * Q * dQ * L**2 + 2 * X * Q**2 * L * dL
          + d**2 * w * (P**2 + 2 * X * P * dP) + 2 * d * d_x * w * X * P**2
          - 2 * P * dP * Q**2 - 2 * P**2 * Q * dQ)
    with np.errstate(divide="ignore", invalid="ignore"):
        return fx / Q**2


def top_function(osc, voltage, X):
    """The discriminant's zero without its cancellation: with P, Q per volt and
    kappa = c + 3/4 eps1 X, the merging of the two frequencies of the curve is
    d^2 X Q^2 kappa / m - d^4 X P^2 / (4 m^2) - U0^2 Q^4 = 0 (docs/harmonic-balance.md)."""
    P, Q, kappa = amplitude_terms(osc, X)
    return (osc.d**2 * X * Q * Q * kappa / osc.m - osc.d**4 * X * P * P / (4 * osc.m**2)
            - voltage**2 * Q**4)


def top_quartic(osc, voltage):
    """Coefficients of :func:`top_function` in X, ascending, one row per voltage.

    Parameters
    ----------
    osc : SingleModeOscillator
        Only m, d, c, eps1, f, g are read.
    voltage : array_like, shape (V,)
        Voltage amplitudes U0, V.

    Returns
    -------
    coefficients : ndarray, shape (V, 5)
    degree : ndarray of int, shape (V,)
        The degree of each row (its highest non-zero coefficient).
    """
    from numpy.polynomial import polynomial as poly

    U = np.atleast_1d(np.asarray(voltage, float))
    P, Q, kappa = (np.array([term, slope]) for term, slope
                   in zip(amplitude_terms(osc, 0.0), amplitude_slopes(osc)))
    Q2 = poly.polymul(Q, Q)
    t1 = osc.d**2 / osc.m * poly.polymul(poly.polymul([0.0, 1.0], Q2), kappa)
    t2 = osc.d**4 / (4 * osc.m**2) * poly.polymul([0.0, 1.0], poly.polymul(P, P))
    t3 = poly.polymul(Q2, Q2)
    pad = lambda c: np.pad(c, (0, 5 - len(c)))  # noqa: E731
    coef = pad(poly.polysub(t1, t2))[None, :] - (U * U)[:, None] * pad(t3)[None, :]
    nonzero = np.abs(coef) > 1e-300
    degree = np.where(nonzero.any(axis=1), 4 - np.argmax(nonzero[:, ::-1], axis=1), 0)
    return coef, degree


def top_omega2(osc, X):
    """Omega^2 where the two sides of the curve merge: kappa / m - d^2 P^2 / (2 m^2 Q^2)."""
    P, Q, kappa = amplitude_terms(osc, X)
    with np.errstate(divide="ignore", invalid="ignore"):
        return kappa / osc.m - osc.d**2 * P**2 / (2 * osc.m**2 * Q**2)


def _polish_top(osc, voltage, X, rel=1e-6):
    """X of a top refined on :func:`top_function` within X (1 +- rel), if it brackets a root."""
    lo, hi = X * (1 - rel), X * (1 + rel)
    f_lo, f_hi = top_function(osc, voltage, lo), top_function(osc, voltage, hi)
    if not f_lo * f_hi < 0:
        return X
    return brentq(lambda x: top_function(osc, voltage, x), lo, hi, xtol=1e-16 * X, rtol=1e-15)


def _fold_residual(osc, voltage, X, *, omega_squared):
    """(F, dF/dX) at (X, w), both zero at a fold; polynomials, so complex steps are exact."""
    P, Q, kappa = _pq(osc, voltage, X)
    return np.array([curve_function(osc, voltage, X, omega_squared=omega_squared),
                     _fold_function(osc, voltage, X, omega_squared=omega_squared) * Q**2])


def _polish_fold(osc, voltage, X, *, omega_squared, steps=3, trust=1e-6):
    """Newton on (F, dF/dX) = 0 in (X, w) from a fold located on the square-root form of the
    curve (whose cancellation limits it to about 1e-10); Jacobian by complex steps."""
    return _newton(_fold_residual, osc, voltage, X, omega_squared=omega_squared, steps=steps, trust=trust)


def polish_top(osc, voltage, X, *, omega_squared, steps=3, trust=1e-6):
    """Newton on (F, dF/dw) = 0 in (X, w = ``omega_squared``) from a top bracketed on a
    discriminant (whose cancellation limits it to about 1e-10); any damping, the non-linear
    one included.  Returns the polished (X, w)."""
    return _newton(_top_residual, osc, voltage, X, omega_squared=omega_squared, steps=steps, trust=trust)


def _newton(residual, osc, voltage, X, *, omega_squared, steps, trust):
    """A few Newton steps on the two equations ``residual`` in (X, w), each within ``trust``
    (relative); stops at the first step that leaves it and keeps the last point."""
    x = np.array([X, omega_squared], float)
    scale = np.abs(x)
    for _ in range(steps):
        r = residual(osc, voltage, x[0], omega_squared=x[1]).real
        J = _jacobian(residual, osc, voltage, x[0], omega_squared=x[1])
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        if not np.all(np.isfinite(step)) or np.any(np.abs(step) > trust * scale):
            break  # not the quadratically converging neighbourhood: keep the bracketed value
        x = x + step
    return float(x[0]), float(x[1])


def _fold_jacobian(osc, voltage, X, *, omega_squared):
    """d(F, dF/dX)/d(X, w) at (X, w), shape (2, 2), by complex steps."""
    return _jacobian(_fold_residual, osc, voltage, X, omega_squared=omega_squared)


def _jacobian(residual, osc, voltage, X, *, omega_squared):
    """d residual / d(X, w) at (X, w), shape (2, 2), by complex steps."""
    w = omega_squared
    scale = (abs(X) or 1.0, abs(w) or 1.0)
    J = np.empty((2, 2))
    for k in range(2):
        dx = [0.0, 0.0]
        dx[k] = 1e-20j * scale[k]
        J[:, k] = residual(osc, voltage, X + dx[0], omega_squared=w + dx[1]).imag / (1e-20 * scale[k])
    return J


def _top_residual(osc, voltage, X, *, omega_squared):
    """(F, dF/dw) at (X, w), both zero at a top (the sides of the curve merge, dX/dw = 0)."""
    w = omega_squared
    P, Q, kappa = _pq(osc, voltage, X)
    d, _ = damping_of(osc, X, omega_squared=w)
    eta = damping_law(osc)[1] * X
    fw = -2 * osc.m * X * Q**2 * (kappa - osc.m * w) + X * P**2 * (d * d + 2 * d * eta * w)
    return np.array([curve_function(osc, voltage, X, omega_squared=w), fw])


def _implicit_sensitivity(residual, osc, voltage, X, *, omega_squared, names):
    """dX/dtheta of a root (X, w) of the two equations ``residual``: implicit differentiation,
    -J^{-1} dr/dtheta, every derivative by complex steps (polynomials in X, w, theta)."""
    from types import SimpleNamespace

    J = _jacobian(residual, osc, voltage, X, omega_squared=omega_squared)
    base = {n: getattr(osc, n, 0.0) for n in ("m", "d", "c", "eps1", "f", "g", "mu2", "mu3")}
    ref = abs(base["d"]) / max(abs(X), 1e-300)
    out = np.empty(len(names))
    for i, name in enumerate(names):
        h = 1e-20 * (abs(base[name]) or (ref if name in ("mu2", "mu3") else 1.0))
        shifted = SimpleNamespace(**{**base, name: base[name] + 1j * h})
        r_theta = residual(shifted, voltage, X, omega_squared=omega_squared).imag / h
        out[i] = -np.linalg.solve(J, r_theta)[0]
    return out


def top_sensitivity(osc, voltage, X, *, omega_squared, names=("d", "c", "eps1", "g", "mu2", "mu3")):
    """dX/dtheta of a top (X = A^2, w = Omega^2 = ``omega_squared`` in (rad/s)^2), which solves
    (F, dF/dw) = 0; for any damping, the non-linear one included (:func:`fold_sensitivity`
    for folds).

    Returns
    -------
    ndarray, shape (len(names),)
    """
    return _implicit_sensitivity(_top_residual, osc, voltage, X, omega_squared=omega_squared, names=names)


def fold_sensitivity(osc, voltage, X, *, omega_squared, names=("d", "c", "eps1", "g")):
    """dX/dtheta of a fold (X = A^2, w = Omega^2 = ``omega_squared`` in (rad/s)^2) for the
    coefficients ``names`` of ``osc``.

    The fold solves (F, dF/dX) = 0 (module docstring); implicit differentiation gives
    d(X, w)/dtheta = -J^{-1} d(F, dF/dX)/dtheta, every derivative by complex steps (the
    functions are polynomials in X, w and the coefficients; ``names`` may include mu2, mu3).

    Returns
    -------
    ndarray, shape (len(names),)
    """
    return _implicit_sensitivity(_fold_residual, osc, voltage, X, omega_squared=omega_squared, names=names)
