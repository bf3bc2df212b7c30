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
from .parameters import with_value

__all__ = ["Profile", "ProfileResult", "profile_intervals", "with_value", "noise_of"]

_CREDIBLE = 0.1  # largest relative difference of an end of the two intervals called credible
_RESTARTS = 4  # starting points of a re-fit whose cost rose above the threshold
_HALVINGS = 8  # step halvings towards a steep crossing


def noise_of(result) -> float:
    """sigma of one residual of a fit: the stated noise, else the residual standard deviation
    (1 for a joint fit, whose residuals are in standard errors); PiezobeamError when neither is
    known.
    """
    gof = getattr(result, "goodness_of_fit", None)
    if gof is None and hasattr(result, "chi2"):
        return 1.0  # a joint fit: residuals in standard errors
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
                      tolerance: float | None = None) -> ProfileResult:
    """Profile-likelihood intervals (module docstring) of the fitted parameters ``names`` (default
    all) of a :class:`FitResult` with the linear loss, or of a :class:`JointFitResult` (residuals
    in standard errors), at confidence ``level``, with at most ``max_steps`` grid points a side;
    each grid point is the result's ``held_fit`` (with the least-squares ``tolerance``, default
    the result's own).
    """
    if not 0 < level < 1:
        raise PiezobeamError(f"level: expected 0 < level < 1, got {level!r}")
    if getattr(result, "loss", "linear") != "linear":
        raise PiezobeamError("profile intervals need a fit with the linear loss (a robust loss has no "
                             "chi-square likelihood)")
    fitted = [n for n, e in result.parameters.items() if e.fitted]
    names = fitted if names is None else list(names)
    for n in names:
        if n not in fitted:
            raise PiezobeamError(f"{n}: not a fitted parameter of this result (fitted: {', '.join(fitted)})")
    sigma = noise_of(result)
    chi2_min = float(result.residuals @ result.residuals) / sigma**2
    counts = [0]
    options = {} if tolerance is None else {"tolerance": tolerance}

    def chi2(name, value, start, starts=1):
        """chi2 - chi2_min with ``name`` held at ``value``, and the others' solution."""
        counts[0] += 1
        cost, solution = result.held_fit(name, value, start, starts, **options)
        return cost / sigma**2 - chi2_min, solution

    threshold = float(stats.chi2.ppf(level, 1))
    z = float(stats.norm.ppf(0.5 + level / 2))
    profiles = {n: _profile(result, n, chi2, threshold, z, max_steps) for n in names}
    open_ends = [n for n, p in profiles.items() if None in p.interval]
    lower = [n for n, p in profiles.items() if np.min(p.chi2) < -1e-6 * max(1.0, chi2_min)]
    message = "; ".join(
        ([f"open interval (threshold not reached within {max_steps} steps): {', '.join(open_ends)}"] if open_ends
         else []) + (["a profile point fits better than the estimate: the fit had not reached the minimum"]
                     if lower else []))
    return ProfileResult(MappingProxyType(profiles), level, threshold, float(sigma), counts[0],
                         not open_ends and not lower, message)


def _profile(result, name, chi2, threshold, z, max_steps) -> Profile:
    """Walk out from the estimate on either side (module docstring); above the threshold a grid
    point is re-fitted from spread starts (a warm start can stick in a local minimum and fake a
    rise)."""
    est = result.parameters[name]
    step0 = 0.5 * est.stderr if est.stderr else 0.1 * (abs(est.value) or 1.0)
    grid, rise = [est.value], [0.0]
    ends = []
    for sign in (-1.0, 1.0):
        start, step, t, prev, end, halved = dict(result.values), step0, est.value, 0.0, None, 0
        for k in range(max_steps):
            if k and k % 4 == 0 and not halved:
                step *= 2
            t_new = t + sign * step
            delta, sol = chi2(name, t_new, start)
            if delta >= threshold:
                again, sol2 = chi2(name, t_new, None, starts=_RESTARTS)
                if again < delta:
                    delta, sol = again, sol2
            grid.append(t_new)
            rise.append(delta)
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
    g, c = np.asarray(grid)[order], np.asarray(rise)[order]
    g.setflags(write=False)
    c.setflags(write=False)
    return Profile(name, float(est.value), g, c, tuple(ends), lin, bool(credible))
