"""Test functions of the path and the location of its bifurcations.

On every point: the parameter component of the unit tangent (changes sign at a fold), the
sign of det [dG/dy; t] (changes at a simple branch point, not at a fold), and, from the
Floquet multipliers, the number of unstable ones that are real positive, real negative
(a change: period doubling) or complex (a change: Neimark-Sacker).  A change between two
points is located on the path between them: the fold by regula falsi on the tangent
component, the others by bisection of the indicator; each trial point is corrected on the
hyperplane through the chord point orthogonal to the chord.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frequency import keyword_arguments
from .continuation import correct, tangent
from .hill import GROWTH_TOLERANCE
from .linalg import bordered, det_sign

__all__ = ["PointTests", "point_tests", "detect", "locate", "KINDS"]

KINDS = ("fold", "branch_point", "period_doubling", "neimark_sacker")
_ANGLE_TOL = 1e-4


@dataclass(frozen=True)
class PointTests:
    """Test-function values of one point (exponents None when stability is off)."""

    slope: float
    det: float
    exponents: np.ndarray | None
    counts: tuple | None


@keyword_arguments()
def unstable_counts(exponents, *, omega, tol=GROWTH_TOLERANCE):
    """(real positive, real negative, complex) counts of multipliers outside the unit circle.

    ``exponents`` are Floquet exponents (rad/s) of a state of excitation frequency ``omega``
    (rad/s, keyword-only); ``tol`` is the growth rate, relative to ``omega``, counted as unstable.
    """
    lam = np.asarray(exponents)
    out = lam.real > tol * omega
    angle = np.angle(np.exp(2j * np.pi * lam.imag / omega))
    pos = np.abs(angle) <= _ANGLE_TOL
    neg = np.abs(np.abs(angle) - np.pi) <= _ANGLE_TOL
    return int(np.sum(out & pos)), int(np.sum(out & neg)), int(np.sum(out & ~pos & ~neg))


@keyword_arguments(positional=3)
def point_tests(Gy, t_y, exponents, *, omega):
    """The :class:`PointTests` of a point from dG/dy, its unit tangent and its Floquet
    exponents (None: stability off) at ``omega`` (rad/s, keyword-only)."""
    counts = None if exponents is None else unstable_counts(exponents, omega=omega)
    return PointTests(slope=float(t_y[-1]), det=det_sign(bordered(Gy, t_y)), exponents=exponents,
                      counts=counts)


def detect(tests):
    """[(kind, i)]: a bifurcation of that kind between points i and i + 1."""
    found = []
    for i, (a, b) in enumerate(zip(tests[:-1], tests[1:])):
        if a.slope * b.slope < 0:
            found.append(("fold", i))
        if a.det * b.det < 0:
            found.append(("branch_point", i))
        if a.counts is not None and b.counts is not None:
            if a.counts[1] != b.counts[1]:
                found.append(("period_doubling", i))
            if a.counts[2] != b.counts[2]:
                found.append(("neimark_sacker", i))
    return found


def _indicator(kind, tests):
    if kind == "fold":
        return tests.slope
    if kind == "branch_point":
        return tests.det
    return tests.counts[1 if kind == "period_doubling" else 2]


def locate(problem, ya, yb, ta, kind, ends, evaluate_tests, s, settings, counters, iterations=30):
    """The point where the ``kind`` test changes between ya and yb (corrected on the path).

    Parameters
    ----------
    ends : (PointTests, PointTests)
        Tests at ya and yb.
    evaluate_tests : callable
        ``evaluate_tests(y, dG/dy, unit_tangent) -> PointTests``.

    Returns
    -------
    ndarray or None
        The located y (None when no trial point converged: the caller keeps the chord estimate).
    """
    row = (yb - ya) / s**2
    lo, hi = 0.0, 1.0
    f_lo, f_hi = (_indicator(kind, e) for e in ends)
    best, side = None, 0
    for _ in range(iterations):
        theta = _trial(kind, lo, hi, f_lo, f_hi)
        guess = ya + theta * (yb - ya)
        got = correct(problem, guess, row, row @ guess, s, settings, counters)
        if got is None:
            break
        y, Gy, _ = got
        t_y = s * tangent(Gy, s, ta / s / np.linalg.norm(ta / s))
        value = _indicator(kind, evaluate_tests(y, Gy, t_y / np.linalg.norm(t_y)))
        best = y
        if kind != "fold":
            lo, hi = (theta, hi) if value == f_lo else (lo, theta)
            if hi - lo < 1e-9:
                break
            continue
        if value * f_lo > 0:      # Illinois: halve the value kept twice in a row
            lo, f_lo, f_hi, side = theta, value, f_hi / 2 if side == -1 else f_hi, -1
        else:
            hi, f_hi, f_lo, side = theta, value, f_lo / 2 if side == 1 else f_lo, 1
        if abs(value) < 1e-13 or hi - lo < 1e-10:
            break
    return best


def _trial(kind, lo, hi, f_lo, f_hi):
    if kind != "fold" or f_hi == f_lo:
        return 0.5 * (lo + hi)
    theta = lo + (hi - lo) * f_lo / (f_lo - f_hi)
    return min(max(theta, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo))
