"""Least-squares identification of the non-linear parameters (paper section 5; the steps in
docs/identification.md section 4).

1. A largest subset of the requested parameters that moves the single-mode coefficients
   independently (:meth:`Problem.structural_rows`, by :data:`PRIORITY`) is fitted, the rest
   held at their starts.
2. ``least_squares`` (:func:`.core.solve`; Jacobian by implicit differentiation of the
   balance) from the start and the ``starts - 1`` best by cost of ``SCREEN x starts`` spread
   points (:func:`.parameters.start_points`).
3. If the data Jacobian of all requested parameters has lower rank than the fitted set, the
   fit is repeated on a smaller one; then the statistics (:mod:`.summarise`).
"""

from __future__ import annotations

import numpy as np

from ..errors import PiezobeamError
from .coefficients import scale_stiffness
from .core import best_of, solve
from .parameters import FREQUENCY_SCALE, PRIORITY, UNITS, ParameterSpace, check_names, number, start_points
from .problem import Problem
from .result import FitResult
from .statistics import NO_EFFECT, ROBUST_LOSSES, check_loss, independent_set, subspaces
from .summarise import summarise

__all__ = ["fit", "LOSSES", "full_vector"]

LOSSES = tuple(ROBUST_LOSSES)
_STRUCTURAL_RTOL = 1e-8
SCREEN = 16  # spread points evaluated per starting point kept


def fit(system, curves, parameters=("youngs_modulus_2", "d31_2"), *, material=None, start=None,
        bounds=None, loss="linear", f_scale=0.05, residuals="relative", starts=8, seed=0,
        calibrate_frequency=False, natural_frequency_hz=None, calibration_mode=None, modal=None,
        solver=None, rtol=1e-6, tolerance=1e-10, max_nfev=None, progress=None,
        noise=None) -> FitResult:
    """Identify material and damping parameters from measured curves.

    Parameters
    ----------
    system : PiezoBeam
        Linear data, layout, convention, and the starting values of the parameters.
    curves : Curve or sequence of Curve
        Measurements (:func:`read_measurements`, :func:`synthesize`).
    parameters : sequence of str or str
        Some of :data:`PARAMETERS` (a comma-separated string is accepted); may be empty with
        ``calibrate_frequency`` (the frequency scale alone is fitted).
    material : str, optional
        Default the only piezoelectric one.
    start, bounds : dict, optional
        name -> starting value, name -> (lower, upper), SI; default the system's values,
        alpha, beta >= 0.
    loss, f_scale : str, float
        scipy's robust loss (:data:`LOSSES`) and its inlier residual scale.
    residuals : {'relative', 'absolute'}
        See :mod:`piezobeam.identify.problem`.
    starts, seed : int
        Starting points (the start and ``starts - 1`` spread points) and the seed of the spread.
    calibrate_frequency : bool
        Also fit a frequency scale s (stiffness x s^2).
    natural_frequency_hz : float, optional
        Set s so that mode ``calibration_mode`` (1-based; default the first curve's) has it.
    modal, solver : optional
        Precomputed modes of ``system``; a steady-state solver (:class:`.forward.ForwardModel`).
    rtol, tolerance : float
        Rank tolerance (singular values above rtol s_1 count); ftol = xtol = gtol.
    max_nfev : int, optional
        Residual evaluations per least-squares run; default 50 + 25 p.
    progress : callable, optional
        Called once per finished starting point.
    noise : float, optional
        Standard deviation of one residual if known (relative, 0.01 = 1 %, or a fraction of
        the largest amplitude for absolute residuals): the covariance uses it and a
        chi-square test checks the fit; else it is estimated (:mod:`.goodness`).

    Returns
    -------
    FitResult

    Examples
    --------
    Synthetic amplitude curves either side of the first resonance (15.58 Hz) of the paper's
    set-up, fitted from a start 7x off:

    >>> import numpy as np
    >>> from piezobeam.system import default_system
    >>> from piezobeam.identify import synthesize, fit
    >>> system = default_system()
    >>> data = [synthesize(system, np.linspace(5, 100, 20), frequency_hz=f, seed=i)
    ...         for i, f in enumerate((15.42, 15.73))]
    >>> result = fit(system, data, ["youngs_modulus_2", "d31_2"],
    ...              start={"youngs_modulus_2": -1e19, "d31_2": -0.005})
    >>> result.success, result.identifiable
    (True, ('youngs_modulus_2', 'd31_2'))
    >>> e2 = result.parameters["youngs_modulus_2"]   # true value -1.4e18 Pa
    >>> bool(abs(e2.value + 1.4e18) < 3 * e2.stderr)
    True
    """
    # with the frequency calibrated, the scale alone may be fitted (a profile's point holds the rest)
    names = () if calibrate_frequency and not len(parameters) else check_names(parameters)
    robust = check_loss(loss)
    if calibrate_frequency and natural_frequency_hz is not None:
        raise PiezobeamError("give either calibrate_frequency or natural_frequency_hz, not both")
    f_scale = number(f_scale, "f_scale", "positive", "the inlier residual scale of the loss")
    starts = _count(starts, "starts")
    rtol = number(rtol, "rtol", "positive", "the rank tolerance")
    tolerance = number(tolerance, "tolerance", "positive", "the least-squares tolerance")
    if max_nfev is not None:
        max_nfev = _count(max_nfev, "max_nfev")
    start = _checked_start(start, names + (("frequency_scale",) if calibrate_frequency else ()))
    if noise is not None:
        noise = number(noise, "noise", "positive", "the standard deviation of the measurement error")
    problem = Problem.build(system, curves, material, modal, solver, residuals)
    cal_mode = problem.forward.setups[0].mode if calibration_mode is None else int(calibration_mode) - 1
    if cal_mode not in problem.templates.modes:
        raise PiezobeamError(f"calibration mode {cal_mode + 1} is not among the fitted curves' modes")
    if natural_frequency_hz is not None:
        if not natural_frequency_hz > 0:
            raise PiezobeamError(f"natural frequency must be positive, got {natural_frequency_hz}")
        problem = problem.with_frequency_scale(
            2 * np.pi * natural_frequency_hz / problem.natural_frequency(cal_mode))
    low = problem.natural_frequency(min(problem.templates.modes))
    space = ParameterSpace.build(scale_stiffness(system, problem.frequency_scale), problem.material,
                                 names, problem.strain_reference, low, start, bounds,
                                 frequency_scale=1.0 if calibrate_frequency else None)
    _check_start_in_bounds(space)
    run = _Run(problem, space, robust, f_scale, tolerance, max_nfev, noise)
    return run.execute(starts, seed, rtol, cal_mode, progress, calibrate_frequency)


def _count(value, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 1:
        raise PiezobeamError(f"{name}: expected a positive integer, got {value!r}")
    return int(value)


def _checked_start(start, fitted) -> dict | None:
    """Starting values: only of fitted parameters, finite numbers."""
    if start is None:
        return None
    out = {}
    for name, value in dict(start).items():
        if name not in fitted:
            raise PiezobeamError(f"start: {name} is not fitted (fitted: {', '.join(fitted)}); a start value "
                                 "only applies to a fitted parameter: fit it too, or set its value in the "
                                 "system file")
        out[name] = number(value, f"start: {name}")
    return out


def _check_start_in_bounds(space: ParameterSpace) -> None:
    for name, v, lo, hi in zip(space.names, space.start, space.lower, space.upper):
        if not lo <= v <= hi:
            raise PiezobeamError(f"start: {name} = {v:g} {UNITS[name]} lies outside its bounds "
                                 f"[{lo:g}, {hi:g}]".rstrip())


class _Run:
    """One fit: counts evaluations and carries the pieces between the steps."""

    def __init__(self, problem: Problem, space: ParameterSpace, loss: str, f_scale, tolerance,
                 max_nfev, noise=None):
        self.problem, self.space, self.noise = problem, space, noise
        self.loss, self.f_scale, self.tol, self.max_nfev = loss, float(f_scale), tolerance, max_nfev
        self.nfev = 0

    def residual_function(self, space):
        inner = self.problem.residual_function(space)

        def fun(x):
            self.nfev += 1
            return inner(x)
        return fun

    def jacobian_function(self, space):
        def jac(x):
            self.nfev += 1
            return self.problem.jacobian(space, x)
        return jac

    def solve(self, space, x0):
        return solve(self.residual_function(space), self.jacobian_function(space), x0, space.x_bounds,
                     loss=self.loss, f_scale=self.f_scale, tolerance=self.tol,
                     max_nfev=self.max_nfev or 50 + 25 * len(x0))

    def screen(self, space, x0, starts: int, seed: int) -> list[np.ndarray]:
        """The start and the best ``starts - 1`` of SCREEN x starts spread points, by cost."""
        if starts <= 1:
            return [x0]
        candidates = start_points(space.names, x0, space.x_bounds, SCREEN * starts, seed)[1:]
        fun = self.residual_function(space)
        costs = [float(np.sum(fun(x) ** 2)) for x in candidates]
        order = np.argsort(costs, kind="stable")[: starts - 1]
        return [x0] + [candidates[i] for i in order]

    def balance(self):
        """Rescale parameters whose unit moves the residuals far more or less than |J_i| ~ sqrt(n)."""
        space = self.space
        J = self.jacobian_function(space)(space.x0)
        target = np.sqrt(J.shape[0])
        norms = np.linalg.norm(J, axis=0)
        off = (norms > NO_EFFECT) & ((norms > 100 * target) | (norms < 0.01 * target))
        off &= np.array([n != FREQUENCY_SCALE for n in space.names])
        if off.any():
            self.space = space.rescaled(np.where(off, target / np.where(off, norms, 1.0), 1.0))

    def execute(self, starts, seed, rtol, cal_mode, progress, calibrated) -> FitResult:
        self.balance()
        space = self.space
        rows, _ = self.problem.structural_rows(space, space.x0)
        free = independent_set(rows, list(space.names), PRIORITY, _STRUCTURAL_RTOL)
        sub, results = self.multistart(space.subspace(free, space.x0)[0], starts, seed, progress)
        best = best_of(results)
        others = [(full_vector(space, sub, r.x), float(r.cost)) for r in results if r is not best]
        final_sub, final, x_full = self.reduce(sub, best, rtol)
        return summarise(self, final_sub, final, x_full, rtol, cal_mode, calibrated,
                         tuple(float(r.cost) for r in results), others)

    def multistart(self, sub, starts, seed, progress):
        """Least squares from the start and the screened spread points; all parameters freed when a
        held start leaves a free one at a bound.  Returns the space fitted and the runs.
        """
        first = self.solve(sub, sub.x0)
        if len(sub.names) < len(self.space.names) and _at_bound(sub, first.x):
            sub = self.space  # a held parameter's start leaves the free one no room: free them all
            first = self.solve(sub, sub.x0)
        results = [first]
        if progress is not None:
            progress()
        for x in self.screen(sub, sub.x0, starts, seed)[1:]:
            results.append(self.solve(sub, x))
            if progress is not None:
                progress()
        return sub, results

    def reduce(self, sub, best, rtol):
        """Refit on a smaller free set if the data Jacobian has lower rank than ``sub``; returns the
        space, the run and x in the space of every requested parameter.
        """
        space = self.space
        x_full = full_vector(space, sub, best.x)
        J = self.jacobian_function(space)(x_full)
        data = subspaces(J, rtol)
        if data.rank >= len(sub.names):
            return sub, best, x_full
        structural = subspaces(self.problem.structural_rows(space, x_full)[0], _STRUCTURAL_RTOL)
        determined = data.determined & structural.determined
        keep = independent_set(J, list(space.names), PRIORITY, rtol,
                               required=[n for n, d in zip(space.names, determined) if d])
        sub, x_sub = space.subspace(keep, x_full)
        best = self.solve(sub, x_sub)
        return sub, best, full_vector(space, sub, best.x)


def _at_bound(space, x) -> bool:
    lo, hi = space.x_bounds
    tol = 1e-3 * np.maximum(1.0, np.abs(x))
    return bool(np.any((x - lo <= tol) | (hi - x <= tol)))


def full_vector(space: ParameterSpace, sub: ParameterSpace, x_sub) -> np.ndarray:
    """x of ``space`` from the x of its subspace ``sub`` (held entries at their held values)."""
    values = {**sub.frozen, **dict(zip(sub.names, np.asarray(x_sub) * sub.scale))}
    return np.array([values.get(n, v0) for n, v0 in zip(space.names, space.start)]) / space.scale


