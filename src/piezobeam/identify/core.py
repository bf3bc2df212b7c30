"""What the single fit and the joint fit share: the least-squares run, and the covariance,
correlation and verdicts of a solution (docs/identification.md, "Statistics")."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from .goodness import Verdict, parameter_verdict
from .result import Estimate
from .statistics import Subspaces, pseudo_covariance, subspaces

__all__ = ["solve", "best_of", "Covariance", "covariance", "estimates"]


def solve(fun: Callable, jac: Callable, x0: np.ndarray, bounds: tuple[np.ndarray, np.ndarray], *,
          loss: str = "linear", f_scale: float = 1.0, tolerance: float = 1e-10,
          max_nfev: int | None = None) -> OptimizeResult:
    """``scipy.optimize.least_squares`` (trust-region reflective) from x0 clipped into the bounds."""
    lo, hi = bounds
    return least_squares(fun, np.clip(x0, lo, hi), jac=jac, bounds=(lo, hi), loss=loss, f_scale=f_scale,
                         method="trf", x_scale=1.0, ftol=tolerance, xtol=tolerance, gtol=tolerance,
                         max_nfev=max_nfev)


def best_of(results: Sequence[OptimizeResult]) -> OptimizeResult:
    """The run of least cost (a NaN cost never wins)."""
    return min(results, key=lambda r: r.cost if np.isfinite(r.cost) else np.inf)


@dataclass(frozen=True, eq=False)
class Covariance:
    """The rank analysis of a (weighted) Jacobian and the covariance it gives.

    ``stderr`` is in the fit's dimensionless x; ``correlation`` is NaN for parameters not
    ``determined`` individually (the mask given, else the data's own).
    """

    data: Subspaces
    sigma2: float
    matrix: np.ndarray
    stderr: np.ndarray
    determined: np.ndarray
    correlation: np.ndarray


def covariance(J: np.ndarray, r: np.ndarray, rtol: float, sigma2: float | None = None,
               structural: np.ndarray | None = None) -> Covariance:
    """sigma^2 (J^T J)^+ on the determined directions (:func:`.statistics.pseudo_covariance`).

    sigma2 None: r^T r / (n - rank).  ``structural``: a further mask of parameters the model's
    structure determines (a parameter counts as determined only where both say so).
    """
    data = subspaces(J, rtol)
    if sigma2 is None:
        sigma2 = float(r @ r) / max(r.size - data.rank, 1)
    cov = pseudo_covariance(data, sigma2)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    determined = data.determined if structural is None else data.determined & structural
    corr = np.full(cov.shape, np.nan)
    ok = determined & (sd > 0)
    corr[np.ix_(ok, ok)] = cov[np.ix_(ok, ok)] / np.outer(sd[ok], sd[ok])
    return Covariance(data, float(sigma2), cov, sd, determined, corr)


def estimates(labels: Iterable[str], units: Iterable[str], values: Iterable[float], starts: Iterable[float],
              stderr: Iterable[float], determined: Iterable[bool], fitted: Iterable[bool],
              quantile: float | None, consistent: bool | None) -> dict[str, Estimate]:
    """An :class:`Estimate` with its verdict (:func:`.goodness.parameter_verdict`) per label; SI
    ``stderr``, used only where ``determined``."""
    out = {}
    for label, unit, v, v0, se, det, fit in zip(labels, units, values, starts, stderr, determined, fitted):
        err = float(se) if det and np.isfinite(se) else None
        if det:
            verdict = parameter_verdict(float(v), err, quantile, consistent, unit)
        else:
            verdict = Verdict(False, None, "the data determine it only in a combination with others" if fit
                              else "held at its start (the data do not determine it)")
        out[label] = Estimate(label, float(v), err, float(v0), unit, verdict.identified, bool(fit), bool(det),
                              verdict.interval, verdict.reason)
    return out
