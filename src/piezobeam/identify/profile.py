"""Profile-likelihood intervals: the parameter fixed on a grid, the others re-fitted.

The profile of theta_j is chi2_j(t) = min over the others of r^T r / sigma^2 at theta_j = t
(sigma the stated noise, else the residual standard deviation); the ``level`` interval is
where chi2_j(t) - chi2_min <= chi2_1(level), the linearised interval where the model is
linear near the solution.  The grid walks outwards from the estimate in steps of half a
standard error (a tenth of the value without one), doubled every four steps, until the
threshold is crossed (interpolated) or ``max_steps`` is reached (an open side, None).  Each
point is a re-fit from the previous point's solution, re-fitted from spread starts above the
threshold (a warm start can fake a rise); a rise steeper than twice the threshold halves the
step, up to 8 times.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from scipy import stats

from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from .coefficients import nonlinear_scalars
from .parameters import with_value
from .problem import Problem

__all__ = ["Profile", "ProfileResult", "profile_intervals", "with_value", "noise_of"]

_CREDIBLE = 0.1  # largest relative difference of an end of the two intervals called credible
_RESTARTS = 4  # starting points of a re-fit whose cost rose above the threshold
_HALVINGS = 8  # step halvings towards a steep crossing


def noise_of(result) -> float:
    """sigma of one residual of a fit: the stated noise, else the residual standard deviation;
    PiezobeamError when neither is known.
    """
    gof = result.goodness_of_fit
    sigma = None if gof is None else (gof.noise if gof.noise_stated else gof.residual_std)
    if sigma is None or not (np.isfinite(sigma) and sigma > 0):
        raise PiezobeamError("the noise is not known: state it (noise=) or fit more points than parameters")
    return float(sigma)


@dataclass(frozen=True, eq=False)
class Profile:
    """The profile of one parameter: the estimate ``value``, the ascending ``grid`` (SI) of values
    the others were re-fitted at and chi2_j - chi2_min there; the profile ``interval`` (None
    for an end not reached), the ``linearised`` value -+ z stderr, and ``credible`` when both
    ends of the two lie within 10 % of the linearised half-width.
    """

    name: str
    value: float
    grid: np.ndarray
    chi2: np.ndarray
    interval: tuple
    linearised: tuple | None
    credible: bool

    def to_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "grid": [float(v) for v in self.grid],
                "chi2": [float(v) for v in self.chi2], "interval": list(self.interval),
                "linearised": None if self.linearised is None else list(self.linearised),
                "credible": self.credible}


@dataclass(frozen=True, eq=False)
class ProfileResult(ResultMixin):
    """Result of :func:`profile_intervals`: ``profiles`` by name, ``threshold`` chi2_1(level),
    ``sigma`` the noise used, ``nfev`` the fits run; ``success`` when every profile closed
    (``status`` NOT_CONVERGED when one stayed open or the fit had not reached the minimum).
    """

    profiles: MappingProxyType
    level: float
    threshold: float
    sigma: float
    nfev: int
    success: bool
    message: str

    _counters = ("nfev",)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict:
        return json_value({"level": self.level, "threshold": self.threshold, "sigma": self.sigma, "nfev": self.nfev,
                           "success": self.success, "status": self.status, "message": self.message,
                           "profiles": {n: p.to_dict() for n, p in self.profiles.items()}})

    def summary(self) -> str:
        """Deprecated: :func:`piezobeam.identify.explain` of the result."""
        from .explain import deprecated_summary

        return deprecated_summary(self)

    def plot(self, ax=None):
        """Every profile chi2 - chi2_min against (t - value) / |value|, the threshold dashed; the Axes."""
        ax = new_axes(ax)
        for p in self.profiles.values():
            ref = abs(p.value) or 1.0
            ax.plot((p.grid - p.value) / ref, p.chi2, "o-", ms=3, label=p.name)
        ax.axhline(self.threshold, color="k", ls="--", lw=0.8)
        ax.set_xlabel("relative change of the parameter")
        ax.set_ylabel("chi^2 - chi^2_min")
        ax.legend(fontsize=8)
        return ax


def profile_intervals(result, names=None, *, level: float = 0.95, max_steps: int = 24,
                      tolerance: float = 1e-10) -> ProfileResult:
    """Profile-likelihood intervals (module docstring) of the fitted parameters ``names`` (default
    all) of a :class:`FitResult` with the linear loss, or of a :class:`JointFitResult` (residuals
    in standard errors), at confidence ``level``, with at most ``max_steps`` grid points a side.
    """
    from .joint import JointFitResult

    if not 0 < level < 1:
        raise PiezobeamError(f"level: expected 0 < level < 1, got {level!r}")
    if isinstance(result, JointFitResult):  # residuals already in standard errors: sigma = 1
        fitted, sigma = list(result.parameters), 1.0
        refit, chi2_min = result.held_fit, result.chi2
    else:
        if result.loss != "linear":
            raise PiezobeamError("profile intervals need a fit with the linear loss (a robust loss has no "
                                 "chi-square likelihood)")
        fitted = [n for n, e in result.parameters.items() if e.fitted]
        sigma = noise_of(result)
        refit = _fit_refit(result, fitted, sigma, tolerance)
        chi2_min = float(np.sum(result.residuals**2)) / sigma**2
    names = fitted if names is None else list(names)
    for n in names:
        if n not in fitted:
            raise PiezobeamError(f"{n}: not a fitted parameter of this result (fitted: {', '.join(fitted)})")
    threshold = float(stats.chi2.ppf(level, 1))
    z = float(stats.norm.ppf(0.5 + level / 2))
    walker = _Walker(result, refit, chi2_min)
    profiles = {n: walker.profile(n, threshold, z, max_steps) for n in names}
    open_ends = [n for n, p in profiles.items() if None in p.interval]
    message = ("" if not open_ends else
               f"open interval (threshold not reached within {max_steps} steps): {', '.join(open_ends)}")
    if walker.lower_cost:
        message = (message + "; " if message else "") + ("a profile point fits better than the estimate: "
                                                         "the fit had not reached the minimum")
    return ProfileResult(MappingProxyType(profiles), level, threshold, float(sigma), walker.nfev,
                         not open_ends and not walker.lower_cost, message)


def _fit_refit(result, fitted, sigma, tolerance):
    """refit(name, value, start, starts) -> (chi2, solution) of a :class:`FitResult`'s problem."""
    from .fit import fit

    ctx = result.context or {}
    modal = ctx.get("modal")
    gof = result.goodness_of_fit
    noise = gof.noise if gof is not None and gof.noise_stated else None
    r = result

    def refit(name, value, start, starts=1):
        system = with_value(r.system, r.material, name, value)
        others = [n for n in fitted if n != name]
        if not others:
            problem = Problem.build(system, r.curves, r.material, modal, residuals=r.residual_kind)
            co = problem.coefficients(nonlinear_scalars(system.material(r.material)), system.damping.alpha,
                                      system.damping.beta)
            res = problem.residuals_of(problem.forward.predict(co))
            return float(np.sum(res**2)) / sigma**2, {}
        calibrated = r.calibration is not None and r.calibration.fitted
        sub = fit(system, r.curves, others, material=r.material,
                  start=None if start is None else {n: start[n] for n in others},
                  residuals=r.residual_kind, starts=starts, modal=modal, tolerance=tolerance,
                  noise=noise, calibrate_frequency=calibrated)
        return float(np.sum(sub.residuals**2)) / sigma**2, sub.values

    return refit


class _Walker:
    """Re-fits with one parameter held (``refit``), from the previous grid point's solution."""

    def __init__(self, result, refit, chi2_min):
        self.result, self.refit, self.chi2_min = result, refit, float(chi2_min)
        self.nfev = 0
        self.lower_cost = False

    def chi2(self, name, value, start, starts=1):
        """chi2 with ``name`` held at ``value``, and the others' solution (from ``start``,
        or from the estimate and ``starts - 1`` spread points when ``start`` is None)."""
        self.nfev += 1
        return self.refit(name, value, start, starts)

    def point(self, name, t, start):
        """chi2 - chi2_min at t; above the threshold the re-fit is repeated from spread starts
        (a warm start can stick in a local minimum and fake a rise)."""
        value, sol = self.chi2(name, t, start)
        if value - self.chi2_min >= self.threshold:
            again, sol2 = self.chi2(name, t, None, starts=_RESTARTS)
            if again < value:
                value, sol = again, sol2
        delta = value - self.chi2_min
        if delta < -1e-6 * max(1.0, self.chi2_min):
            self.lower_cost = True
        return delta, sol

    def profile(self, name, threshold, z, max_steps) -> Profile:
        self.threshold = threshold
        est = self.result.parameters[name]
        step0 = 0.5 * est.stderr if est.stderr else 0.1 * (abs(est.value) or 1.0)
        grid, chi2 = [est.value], [0.0]
        ends = []
        for sign in (-1.0, 1.0):
            start, step, t, prev, end, halved = dict(self.result.values), step0, est.value, 0.0, None, 0
            for k in range(max_steps):
                if k and k % 4 == 0 and not halved:
                    step *= 2
                t_new = t + sign * step
                delta, sol = self.point(name, t_new, start)
                grid.append(t_new)
                chi2.append(delta)
                if delta >= threshold and delta - prev > 2 * threshold and halved < _HALVINGS:
                    step, halved = step / 2, halved + 1  # a steep rise: close in on the crossing
                    continue
                if delta >= threshold:
                    end = t + (t_new - t) * (threshold - prev) / (delta - prev)
                    break
                t, prev, start = t_new, delta, sol
            ends.append(end)
        order = np.argsort(grid)
        lin = None if est.stderr is None else (est.value - z * est.stderr, est.value + z * est.stderr)
        credible = lin is not None and None not in ends and all(
            abs(a - b) <= _CREDIBLE * z * est.stderr for a, b in zip(lin, ends))
        g, c = np.asarray(grid)[order], np.asarray(chi2)[order]
        g.setflags(write=False)
        c.setflags(write=False)
        return Profile(name, float(est.value), g, c, tuple(ends), lin, bool(credible))
