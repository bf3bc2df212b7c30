"""Positive real roots of many low-degree polynomials at once (batched companion matrices).

A loop of ``np.roots`` costs tens of microseconds a polynomial; stacking the companion matrices into one
(N, 5, 5) array and calling ``np.linalg.eigvals`` once is several times faster.  Large
stacks are split over the available cores (LAPACK releases the GIL).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import numpy as np

__all__ = ["positive_real_roots", "positive_real_candidates"]

_IMAG_TOL = 1e-7  # |Im x| / |x| below which an eigenvalue counts as real
_CHUNK = 2500  # smallest share of a stack worth a thread


def positive_real_roots(coeffs, degree, lowest=None, newton_steps=2):
    """Positive real roots of sum_i coeffs[..., i] x^i, padded with NaN, ascending.

    Parameters
    ----------
    coeffs : ndarray, shape (N, n + 1)
        Ascending coefficients; ``n`` is the largest degree.
    degree : ndarray of int, shape (N,)
        The polynomial's true degree at each point (coeffs[i, degree[i]] != 0); higher
        coefficients are ignored.  Degree 0 or less: no roots.
    lowest : ndarray of int, shape (N,), optional
        Power of x that can be factored out (coefficients below it are zero); x = 0 is not
        reported.  Default 0.
    newton_steps : int
        Newton polishing steps on the original polynomial.

    Returns
    -------
    ndarray, shape (N, n)
        The roots x > 0, NaN in the unused slots.

    Examples
    --------
    >>> positive_real_roots(np.array([[-6.0, 11.0, -6.0, 1.0]]), np.array([3]))
    array([[1., 2., 3.]])
    """
    coeffs = np.asarray(coeffs, float)
    rows, x = positive_real_candidates(coeffs, degree, lowest, newton_steps)
    out = np.full((coeffs.shape[0], coeffs.shape[1] - 1), np.nan)
    order = np.lexsort((x, rows))
    rows, x = rows[order], x[order]
    out[rows, _rank_within(rows)] = x
    return out


def positive_real_candidates(coeffs, degree, lowest=None, newton_steps=2):
    """The positive real roots as a flat list: (row index, root), both shape (K,)."""
    coeffs = np.asarray(coeffs, float)
    N = coeffs.shape[0]
    degree = np.asarray(degree, int)
    lowest = np.zeros(N, int) if lowest is None else np.asarray(lowest, int)
    order = degree - lowest
    rows, xs = [], []
    for r in np.unique(order[order > 0]):
        idx = np.flatnonzero(order == r)
        y = _roots_of_order(coeffs[idx], lowest[idx], r)
        hit = np.nonzero(np.isfinite(y))
        rows.append(idx[hit[0]])
        xs.append(y[hit])
    rows = np.concatenate(rows) if rows else np.zeros(0, int)
    x = np.concatenate(xs) if xs else np.zeros(0)
    c = coeffs[rows]
    for _ in range(newton_steps):
        x = _newton_step(c, x)
    keep = x > 0
    return rows[keep], x[keep]


def _rank_within(rows):
    """0, 1, 2 ... within each run of equal (sorted) row indices."""
    start = np.r_[0, np.flatnonzero(np.diff(rows)) + 1]
    first = np.repeat(start, np.diff(np.r_[start, rows.size]))
    return np.arange(rows.size) - first


def _roots_of_order(coeffs, lowest, r):
    """Real positive roots of the reduced polynomials of order r, shape (M, r), NaN elsewhere."""
    M = coeffs.shape[0]
    powers = lowest[:, None] + np.arange(r + 1)[None, :]
    c = np.take_along_axis(coeffs, powers, axis=1)  # (M, r + 1), c[:, r] != 0
    # Scale x = s y with s the geometric mean of the root magnitudes, so |y| ~ 1.
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.abs(c[:, 0] / c[:, r]) ** (1.0 / r)
    s = np.where((s > 0) & np.isfinite(s), s, 1.0)
    monic = c[:, :r] / (c[:, r:r + 1] * s[:, None] ** (r - np.arange(r))[None, :])
    companion = np.zeros((M, r, r))
    companion[:, np.arange(r - 1), np.arange(1, r)] = 1.0
    companion[:, r - 1, :] = -monic
    y = _eigvals(companion)
    real = (np.abs(y.imag) <= _IMAG_TOL * np.abs(y)) & (y.real > 0)
    return np.where(real, y.real * s[:, None], np.nan)


@lru_cache(maxsize=1)
def _pool():
    return ThreadPoolExecutor(max_workers=min(8, os.cpu_count() or 1))


def _eigvals(stack):
    """np.linalg.eigvals of an (M, r, r) stack, in parallel chunks when M is large."""
    parts = min(8, os.cpu_count() or 1, stack.shape[0] // _CHUNK)
    if parts < 2:
        return np.linalg.eigvals(stack)
    return np.concatenate(list(_pool().map(np.linalg.eigvals, np.array_split(stack, parts))))


def _newton_step(coeffs, x):
    """One safeguarded Newton step per root (coeffs: (K, n + 1), x: (K,))."""
    value = np.zeros_like(x)
    slope = np.zeros_like(x)
    for i in range(coeffs.shape[1] - 1, -1, -1):
        slope = slope * x + value
        value = value * x + coeffs[:, i]
    with np.errstate(divide="ignore", invalid="ignore"):
        step = value / slope
    return np.where(np.abs(step) < 0.1 * np.abs(x), x - step, x)
