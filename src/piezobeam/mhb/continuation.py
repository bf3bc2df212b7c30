"""Pseudo-arclength continuation of G(y) = 0, G: R^(p+1) -> R^p, knowing nothing of the model.

A *problem* supplies

- ``evaluate(y) -> (G, dG/dy)``, dG/dy of shape (p, p+1), dense or sparse;
- ``scale(y) -> s`` (p+1,): the magnitudes that make the unknowns comparable (the
  continuation works in z = y / s, and grows s with the largest |y| met);
- ``monitor`` (p+1,) and ``bounds`` (lo, hi): the path runs while lo <= monitor @ y <= hi,
  and its last point is landed exactly on the bound it crosses;
- ``describe(y) -> str``: where a point is, for messages.

Steps are predicted along the unit tangent, corrected by Newton on the bordered system
[G; t . (z - z_pred)] = 0, and adapted to the Newton iteration count; a failed step (no
convergence, a tangent turning by more than ``max_angle``) is retried with half the step,
down to ``step_min``; the result says where and why the path ended.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from ..results import Status
from .linalg import factor, scaled_bordered

__all__ = ["Ending", "Settings", "Trace", "trace", "correct", "tangent"]


class Ending(enum.Enum):
    """How a continuation ended (:attr:`~piezobeam.mhb.SteadyPath.ending`); :attr:`status` maps it
    onto the project's :class:`piezobeam.results.Status`."""

    COMPLETED = "completed"          # reached the far end of the range
    LEFT_RANGE = "left_range"        # turned back and left the range at its start
    STOPPED = "stopped"              # a guard stopped it (e.g. an amplitude limit)
    MAX_STEPS = "max_steps"          # step budget exhausted
    STEP_TOO_SMALL = "step_too_small"  # corrector failed at the smallest step
    START_FAILED = "start_failed"    # the first point did not converge

    @property
    def success(self) -> bool:
        return self in (Ending.COMPLETED, Ending.LEFT_RANGE, Ending.STOPPED)

    @property
    def status(self) -> Status:
        """SUCCESS for a path that ended where it should; NOT_CONVERGED when a budget ran out or
        the corrector failed (at the start, or at the smallest step)."""
        return Status.of(self.success, Status.NOT_CONVERGED)


@dataclass(frozen=True)
class Settings:
    """Step control (steps in the scaled unknowns z = y / s).

    Attributes
    ----------
    step, step_min, step_max : float
        Initial, smallest and largest arclength step.
    max_steps : int
        Largest number of accepted steps.
    tolerance : float
        Newton stops when max |dz| < tolerance.
    max_iterations : int
        Newton iterations per correction.
    max_angle : float
        Largest turn of the tangent between two points, rad.
    """

    step: float = 0.02
    step_min: float = 1e-7
    step_max: float = 0.1
    max_steps: int = 2000
    tolerance: float = 1e-10
    max_iterations: int = 10
    max_angle: float = 0.3


@dataclass
class Counters:
    nfev: int = 0
    steps: int = 0
    rejected: int = 0


@dataclass
class Trace:
    """The raw path: points y, unit tangents (in y), observations, and how it ended."""

    points: list = field(default_factory=list)
    tangents: list = field(default_factory=list)
    observations: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    ending: Ending = Ending.START_FAILED
    message: str = ""
    counters: Counters = field(default_factory=Counters)


def correct(problem, y, row, target, s, settings, counters, factors=None, estimate=False):
    """Newton on [G(y); row . y - target] = 0 in z = y / s; returns (y, dG/dy, iterations) or None.

    Converged when max |dz| < tolerance, or when it stalls below 1000 tolerance (the
    round-off floor of an ill-conditioned model) instead of still falling quadratically.
    With ``estimate`` also when the contraction estimate of the next correction,
    |dz_k|^2 / |dz_(k-1)| (an upper bound while Newton converges quadratically), is below the
    tolerance: one evaluation fewer, but the returned dG/dy is then that of the iterate
    before the last correction (good for a predictor, not for stability or test functions).
    ``factors``, a list, receives the LU factors of the last bordered matrix [dG/dy s; row s]
    (the one :func:`tangent` needs when ``row s`` is the reference tangent).
    """
    y = np.array(y, dtype=float)
    prev = math.inf
    for it in range(1, settings.max_iterations + 1):
        G, Gy = problem.evaluate(y)
        counters.nfev += 1
        rhs = np.append(G, row @ y - target)
        if not np.all(np.isfinite(rhs)):
            return None
        try:
            lu = factor(scaled_bordered(Gy, s, row * s))
        except np.linalg.LinAlgError:
            return None
        dz = lu.solve(-rhs)
        if factors is not None:
            factors[:] = [lu]
        size = float(np.max(np.abs(dz)))
        stalled = size < 1e3 * settings.tolerance and size > 0.25 * prev
        if not math.isfinite(size) or (it > 2 and size > prev and not stalled):
            return None
        y = y + s * dz
        # the next correction is at most size * (size / prev) while Newton contracts: the
        # iterate is then within the tolerance without another evaluation
        bound = size * size / prev if estimate and it > 1 and size < 0.5 * prev else math.inf
        if size < settings.tolerance or bound < settings.tolerance or stalled:
            return y, Gy, it
        prev = size
    return None


def tangent(Gy, s, reference, lu=None):
    """Unit tangent in z = y / s of the curve, oriented along ``reference`` (a z-vector).

    ``lu``: the factors of [dG/dy diag(s); reference] when already at hand.  Where the
    bordered matrix is singular (exactly on a branch point) the reference is kept.
    """
    rhs = np.zeros(Gy.shape[0] + 1)
    rhs[-1] = 1.0
    try:
        t = (lu or factor(scaled_bordered(Gy, s, reference))).solve(rhs)
    except np.linalg.LinAlgError:
        return reference / np.linalg.norm(reference)
    if not np.all(np.isfinite(t)):
        return reference / np.linalg.norm(reference)
    t = t / np.linalg.norm(t)
    return t if t @ reference >= 0 else -t


class _Tracer:
    def __init__(self, problem, settings, observe, direction):
        self.problem, self.settings, self.observe = problem, settings, observe
        self.direction = direction
        self.out = Trace()
        self.lo, self.hi = problem.bounds
        self.w = np.asarray(problem.monitor, dtype=float)
        self.curvature = None

    def start(self, y_guess, start_value):
        self.s = np.asarray(self.problem.scale(y_guess), dtype=float)
        got = correct(self.problem, y_guess, self.w, start_value, self.s, self.settings, self.out.counters)
        if got is None:
            self.out.message = f"no steady state found at the start ({self.problem.describe(y_guess)})"
            return False
        y, Gy, it = got
        self.s = np.maximum(self.s, self.problem.scale(y))
        ref = self.direction * self.w * self.s
        self.t = tangent(Gy, self.s, ref / np.linalg.norm(ref))
        self._accept(y, Gy, self.t, it)
        return True

    def _accept(self, y, Gy, t_z, iterations):
        t_y = self.s * t_z
        self.out.points.append(y)
        self.out.tangents.append(t_y / np.linalg.norm(t_y))
        self.out.iterations.append(iterations)
        self.out.observations.append(self.observe(y, Gy, t_y) if self.observe else None)

    def run(self):
        st, out = self.settings, self.out
        h = st.step
        while out.counters.steps < st.max_steps:
            y, t = out.points[-1], self.t
            y_pred = y + h * self.s * t
            if self.curvature is not None:
                y_pred = y_pred + h * h * self.s * self.curvature
            m = self.w @ y_pred
            landing = m > self.hi or m < self.lo
            if landing:
                row, target = self.w, (self.hi if m > self.hi else self.lo)
            else:
                row = t / self.s
                target = row @ y + h
            factors = []
            got = correct(self.problem, y_pred, row, target, self.s, st, out.counters, factors,
                          estimate=self.observe is None)
            if got is not None:
                y_new, Gy, it = got
                t_new = tangent(Gy, self.s, t, None if landing else factors[0])
                if landing or t_new @ t >= math.cos(st.max_angle) or h <= st.step_min:
                    self._advance(y_new, Gy, t_new, it)
                    if landing:
                        if target == self._far():
                            return self._finish(Ending.COMPLETED, f"reached {self.problem.describe(y_new)}")
                        return self._finish(Ending.LEFT_RANGE, "the path turned back and left the range at "
                                                               f"{self.problem.describe(y_new)}")
                    stop = self.problem.guard(y_new)
                    if stop:
                        return self._finish(Ending.STOPPED, stop)
                    h = min(st.step_max, h * _growth(it))
                    continue
            out.counters.rejected += 1
            if h <= st.step_min:
                return self._finish(Ending.STEP_TOO_SMALL,
                                    f"no convergence at the smallest step {st.step_min:g} after "
                                    f"{self.problem.describe(y)}")
            h = max(st.step_min, 0.5 * h)
        return self._finish(Ending.MAX_STEPS, f"{st.max_steps} steps used; last point at "
                                              f"{self.problem.describe(out.points[-1])}")

    def _far(self):
        return self.hi if self.direction > 0 else self.lo

    def _advance(self, y, Gy, t_z, it):
        self.out.counters.steps += 1
        s_old = self.s
        previous = self.out.points[-1]
        self._accept(y, Gy, t_z, it)
        self.s = np.maximum(s_old, self.problem.scale(y))
        t = s_old * t_z / self.s
        self.t = t / np.linalg.norm(t)
        self.curvature = _curvature(previous / self.s, y / self.s, self.t)

    def _finish(self, ending, message):
        self.out.ending, self.out.message = ending, message
        return self.out


def _curvature(z_prev, z, t):
    """c of the parabola z(sigma) = z + sigma t + sigma^2 c through z_prev (sigma = t . (z - z_prev) along t).

    The predictor z + h t + h^2 c is then second-order accurate; None when the previous
    point lies (almost) beside the tangent line or the parabola turns by more than 1 rad per unit step.
    """
    d = z_prev - z
    sigma = float(t @ d)
    if sigma >= -1e-12:
        return None
    c = (d - sigma * t) / sigma**2
    return c if float(np.linalg.norm(c)) * abs(sigma) <= 1.0 else None


def _growth(iterations):
    return {1: 2.0, 2: 2.0, 3: 1.5, 4: 1.15, 5: 0.9}.get(iterations, 0.6)


def trace(problem, y_guess, *, start_value, direction=+1, settings=Settings(), observe=None) -> Trace:
    """Continue the solution curve of ``problem`` from near ``y_guess``.

    Parameters
    ----------
    problem : object
        See the module docstring.
    y_guess : ndarray, shape (p+1,)
        Predictor of the first point; it is corrected with monitor @ y = start_value.
    start_value : float
        Value of the monitored quantity at the first point.
    direction : {+1, -1}
        Initial direction of the monitored quantity.
    settings : Settings
    observe : callable, optional
        ``observe(y, dG/dy, unit_tangent) -> object`` stored for every accepted point.

    Returns
    -------
    Trace
    """
    tracer = _Tracer(problem, settings, observe, direction)
    if not tracer.start(np.asarray(y_guess, dtype=float), start_value):
        return tracer.out
    return tracer.run()
