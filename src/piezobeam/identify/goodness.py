"""Does the fit describe the data, and which estimates are narrow enough to call identified
(docs/identification.md section 5).

A parameter is *identified* when (1) the data determine it individually (:mod:`.statistics`),
(2) the model is consistent with the data (:func:`goodness_of_fit`: chi-square against a
stated noise, else the lack-of-fit F against the noise of the scatter of neighbouring points,
Gasser, Sroka & Jennen-Steinmetz, Biometrika 73, 1986; and a Wald-Wolfowitz runs test of the
residual signs; inconsistent when either rejects at ``LEVEL``, a fit below ``EXACT`` rms is
exact), and (3) its 95 % interval value +- q stderr neither contains zero nor spans more
than a factor ``MAX_SPAN`` (q normal for a stated noise, Student's t with n - rank degrees
of freedom otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ..results import json_value

__all__ = ["GoodnessOfFit", "goodness_of_fit", "noise_from_scatter", "runs_test", "Verdict",
           "parameter_verdict", "interval_quantile", "LEVEL", "MAX_SPAN", "EXACT"]

LEVEL = 0.01  # significance level of the goodness-of-fit tests
MAX_SPAN = 10.0  # largest ratio of the ends of a 95 % interval of an identified parameter
EXACT = 1e-8  # rms residual below which the fit reproduces the data to the model's accuracy
MIN_RUNS_POINTS = 10  # fewer residuals (of both signs) than this: no runs test


@dataclass(frozen=True)
class GoodnessOfFit:
    """The residual against the noise, and its structure.

    ``test`` is ``chi-square`` (the stated ``noise``) or ``lack-of-fit`` (``noise`` estimated
    from the scatter, None for too few points), in the units of the residuals;
    ``residual_std`` s = sqrt(r^T r / (n - rank)); ``statistic`` chi^2 or F = s^2 / noise^2 on
    ``dof`` with its upper-tail ``p_value``; ``runs`` of the residual signs along the curves
    against ``runs_expected`` for random signs, lower tail ``runs_p_value``; ``consistent``
    None when neither test could be made.
    """

    test: str
    noise: float | None
    noise_stated: bool
    residual_std: float
    statistic: float | None
    dof: tuple
    p_value: float | None
    runs: float | None
    runs_expected: float | None
    runs_p_value: float | None
    consistent: bool | None
    message: str

    def to_dict(self) -> dict:
        return json_value({**vars(self), "level": LEVEL})


def noise_from_scatter(abscissa, data, denominators) -> tuple[float, int]:
    """(sigma, m) of one residual from the scatter of neighbouring points (module docstring): per
    curve the swept quantity, the amplitudes (m) and the residual denominators; sigma NaN when
    no curve has three points, m the number of pseudo-residuals.
    """
    total, m = 0.0, 0
    for x, y, den in zip(abscissa, data, denominators):
        if len(x) < 3:
            continue
        order = np.argsort(x, kind="stable")
        x, y, den = (np.asarray(v, float)[order] for v in (x, y, den))
        span = x[2:] - x[:-2]
        a = np.where(span > 0, (x[2:] - x[1:-1]) / np.where(span > 0, span, 1.0), 0.5)
        b = 1.0 - a
        e = (a * y[:-2] + b * y[2:] - y[1:-1]) / den[1:-1]
        total += float(np.sum(e**2 / (a**2 + b**2 + 1.0)))
        m += e.size
    return (math.sqrt(total / m) if m else float("nan")), m


def runs_test(residual_groups) -> tuple[float | None, float | None, float | None]:
    """(runs, expected runs, lower-tail p) of the residual signs, pooled over the groups (one
    curve's residuals each, in the order of its swept quantity; zeros dropped); None when fewer
    than MIN_RUNS_POINTS signs or one sign in every group.
    """
    runs = mean = var = 0.0
    count = 0
    for r in residual_groups:
        s = np.sign(np.asarray(r, float))
        s = s[s != 0]
        if s.size == 0:
            continue
        n1, n2 = float(np.sum(s > 0)), float(np.sum(s < 0))
        n = n1 + n2
        runs += 1.0 + float(np.sum(s[1:] != s[:-1]))
        mean += 1.0 + 2.0 * n1 * n2 / n
        var += 2.0 * n1 * n2 * (2.0 * n1 * n2 - n) / (n * n * (n - 1.0)) if n > 1 else 0.0
        count += s.size
    if count < MIN_RUNS_POINTS or var <= 0:
        return None, None, None
    z = (runs - mean + 0.5) / math.sqrt(var)  # continuity correction
    return runs, mean, float(stats.norm.cdf(z))


def goodness_of_fit(residuals, rank: int, curves_abscissa, curves_data, denominators,
                    noise: float | None = None) -> GoodnessOfFit:
    """The tests of the module docstring on the residuals of each curve (loss-weighted where a
    robust loss is used), with ``rank`` determined directions, per curve the swept quantity,
    amplitudes and residual denominators, and the stated ``noise`` of one residual if known.
    """
    r = np.concatenate([np.asarray(g, float) for g in residuals])
    n = r.size
    dof1 = n - rank
    s = math.sqrt(float(r @ r) / dof1) if dof1 > 0 else float("nan")
    rms = math.sqrt(float(r @ r) / n) if n else 0.0
    ordered = [np.asarray(g, float)[np.argsort(x, kind="stable")] for g, x in zip(residuals, curves_abscissa)]
    stated = noise is not None
    if noise is not None:
        test, sigma, m = "chi-square", float(noise), 0
    else:
        test = "lack-of-fit"
        sigma, m = noise_from_scatter(curves_abscissa, curves_data, denominators)
    known = sigma if math.isfinite(sigma) else None
    if rms < EXACT:
        return GoodnessOfFit(test, known, stated, s, None, (), None, None, None, None, True,
                             f"the model reproduces the data exactly (rms residual {rms:.2g})")
    statistic = p = None
    dof: tuple = ()
    if dof1 > 0 and stated:
        statistic, dof = float(r @ r) / sigma**2, (float(dof1),)
        p = float(stats.chi2.sf(statistic, dof1))
    elif dof1 > 0 and m > 0 and sigma > 0:  # zero scatter (neighbours on straight lines): no estimate
        dof = (float(dof1), 18.0 * m / 35.0)
        statistic = s**2 / sigma**2
        p = float(stats.f.sf(statistic, *dof))
    runs, expected, runs_p = runs_test(ordered)
    tested = [q for q in (p, runs_p) if q is not None]
    consistent = None if not tested else all(q >= LEVEL for q in tested)
    message = _message(test, stated, sigma, s, statistic, dof, p, runs, expected, runs_p, consistent)
    return GoodnessOfFit(test, known, stated, s, statistic, dof, p, runs, expected, runs_p, consistent, message)


def _message(test, stated, sigma, s, statistic, dof, p, runs, expected, runs_p, consistent) -> str:
    parts = []
    if p is not None and stated:
        parts.append(f"chi-square {statistic:.4g} on {dof[0]:.0f} degrees of freedom against the stated "
                     f"noise {sigma:.3g} (p = {p:.3g})")
    elif p is not None:
        parts.append(f"residual {s:.3g} against the noise {sigma:.3g} estimated from the scatter of "
                     f"neighbouring points: F = {statistic:.3g} (p = {p:.3g})")
    elif sigma == 0:
        parts.append("the scatter of neighbouring points is zero (they lie on straight lines), so it gives "
                     "no noise to compare the residual with")
    else:
        parts.append("too few points to compare the residual with the noise")
    if runs_p is not None:
        parts.append(f"{runs:.0f} sign runs of the residuals along the curves, {expected:.1f} expected "
                     f"for random signs (p = {runs_p:.3g})")
    verdict = ("not tested" if consistent is None else "consistent" if consistent else
               "INCONSISTENT: the model does not describe the data within the noise")
    return f"{verdict}; " + "; ".join(parts)


def interval_quantile(dof: int, noise_stated: bool) -> float | None:
    """q of a two-sided 95 % interval: normal if the noise is stated, else Student's t."""
    if noise_stated:
        return float(stats.norm.ppf(0.975))
    return float(stats.t.ppf(0.975, dof)) if dof >= 1 else None


@dataclass(frozen=True)
class Verdict:
    """Whether one determined parameter is identified, its 95 % interval (SI) and why not."""

    identified: bool
    interval: tuple | None
    reason: str


def parameter_verdict(value: float, stderr: float | None, quantile: float | None,
                      consistent: bool | None, unit: str = "") -> Verdict:
    """The verdict of rule 3 (module docstring) for a parameter the data determine."""
    if stderr is None or quantile is None:
        return Verdict(False, None, "no degrees of freedom are left to estimate the noise "
                                    "(no more points than determined directions)")
    half = quantile * stderr
    interval = (value - half, value + half)
    u = f" {unit}" if unit else ""
    text = f"its 95 % interval [{interval[0]:.3g}, {interval[1]:.3g}]{u}"
    if half >= abs(value):
        return Verdict(False, interval, f"{text} includes zero: the data do not fix its sign")
    span = (abs(value) + half) / (abs(value) - half)
    if span > MAX_SPAN:
        return Verdict(False, interval, f"{text} spans a factor {span:.3g}: the data do not fix its "
                                        "order of magnitude")
    if consistent is False:
        return Verdict(False, interval, "the model does not describe the data within the noise "
                                        "(see goodness of fit), so the estimate means nothing")
    return Verdict(True, interval, "")
