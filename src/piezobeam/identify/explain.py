"""Identification results in words: the one home of their text (what the CLI prints).

:func:`explain` renders a fit (combinations, what they act on, which data would help), a
joint fit, profile intervals, a posterior and an experiment design.

From fundamental-harmonic amplitudes at most E2 (eps1), gamma2 (g), one damping value per
mode (d = alpha m + beta c) and a frequency scale are determined: q (E_c^(1)) and h (gamma1)
vanish for a symmetric layout and give only a constant and 2 Omega in any layout
(docs/identification.md section 5).
"""

from __future__ import annotations

import warnings
from functools import singledispatch

import numpy as np

from .design import DesignResult
from .joint import JointFitResult
from .parameters import FREQUENCY_SCALE, UNITS
from .posterior import Posterior
from .profile import ProfileResult
from .result import FitResult

__all__ = ["COEFFICIENT_LABELS", "describe", "explain", "suggestions", "format_value", "deprecated_summary"]

COEFFICIENT_LABELS = {
    "d": "d (damping, alpha m + beta c)",
    "c": "c (linear stiffness, frequency)",
    "eps1": "eps1 (cubic stiffness, from E_c^(2))",
    "g": "g (parametric term, from gamma2 = E0 d2 + E2 d0 + E1 d1)",
    "q": "q (quadratic stiffness, from E_c^(1))",
    "h": "h (parametric linear term, from gamma1 = E0 d1 + E1 d0)",
    "mu2": "mu2 (non-linear damping p^2 p', from zeta_2)",
    "mu3": "mu3 (non-linear damping p'^3, from zeta_3)",
}


def format_value(value: float, unit: str = "") -> str:
    """``1.234e+18 Pa`` style."""
    if value is None or not np.isfinite(value):
        return "n/a"
    return f"{value:.4g}{' ' + unit if unit else ''}"


def describe(vector, names, scale, rows=None, row_labels=()) -> tuple[str, str]:
    """A direction ``vector`` (unit, in x = value / scale) in words: the weights, e.g. ``+0.96
    d31_2/(0.0213 m/V) - 0.28 youngs_modulus_2/(6.7e+18 Pa)``, and the coefficients it moves
    with their shares (from the row-normalised structural Jacobian ``rows`` labelled by
    (coefficient, mode)).
    """
    v = np.asarray(vector, float)
    if v[np.argmax(np.abs(v))] < 0:
        v = -v
    order = np.argsort(-np.abs(v))
    terms = []
    for i in order:
        if abs(v[i]) < 0.01:
            continue
        unit = UNITS[names[i]]
        per = (f"/({scale[i]:.3g}{' ' + unit if unit else ''})" if np.isfinite(scale[i])
               else " (no effect)")
        terms.append(f"{'-' if v[i] < 0 else '+'}{abs(v[i]):.3f} {names[i]}{per}")
    weights = " ".join(terms) if terms else "(none)"
    return weights, _acts_on(v, rows, row_labels)


def _acts_on(v, rows, labels) -> str:
    if rows is None or len(labels) == 0:
        return ""
    effect = np.asarray(rows) @ v
    total = float(np.sum(effect**2))
    if total < 1e-16:
        return "no single-mode coefficient (no effect on the model)"
    share = effect**2 / total
    parts = [f"{COEFFICIENT_LABELS[c].split(' (')[0]} of mode {k} {100 * s:.0f} %"
             for (c, k), s in sorted(zip(labels, share), key=lambda t: -t[1]) if s >= 0.01]
    return ", ".join(parts)


def suggestions(not_identifiable, modes_used, kinds) -> list[str]:
    """What data would separate the parameters that were not determined individually."""
    bad = set(not_identifiable)
    out = []
    if bad & {"youngs_modulus_1", "d31_1"}:
        out.append(
            "E_c^(1) and d31^(1) enter the fundamental-harmonic response only through the product "
            "E1 d1 in gamma2 = E0 d2 + E2 d0 + E1 d1; their own terms (q from E1, h from gamma1) vanish "
            "for a symmetric layout and give only a constant and the 2 Omega harmonic in any layout. "
            "To separate them use an asymmetric layout (a patch on one face, or patches shifted "
            "against each other) and measure the 2 Omega harmonic; otherwise fix them (do not fit them).")
    if "d31_2" in bad:
        out.append(
            "d31^(2) is only determined within gamma2 = E0 d2 + E2 d0 + E1 d1: with E_c^(1) and d31^(1) "
            "fixed (not fitted) the data give d31^(2).")
    if "youngs_modulus_2" in bad:
        out.append(
            "E_c^(2) (through eps1) and gamma2 (through g) need curves that weigh them differently: "
            "amplitude-vs-voltage curves at two frequencies, or a curve through resonance plus a "
            "backbone.")
    if bad & {"alpha", "beta"}:
        out.append(
            f"alpha and beta enter as d_k = alpha m_k + beta c_k, one number per mode; the data use "
            f"mode(s) {', '.join(str(k + 1) for k in modes_used)}. Add a curve of another mode "
            "(e.g. the backbone at the second resonance) to separate them, or fit only one.")
    if FREQUENCY_SCALE in bad:
        out.append("the frequency scale needs data through or near resonance (a sweep or a backbone).")
    return out


@singledispatch
def explain(result) -> str:
    """An identification result in words (what ``piezobeam identify`` and ``design-experiment``
    print): a :class:`FitResult` (parameters, identifiability, combinations, calibration,
    warnings and suggestions), a :class:`JointFitResult`, :class:`ProfileResult`,
    :class:`Posterior` or :class:`DesignResult`."""
    raise TypeError(f"explain: no text for a {type(result).__name__}")


def deprecated_summary(result) -> str:
    """``result.summary()``, the old name of :func:`explain`."""
    warnings.warn(f"{type(result).__name__}.summary() is now piezobeam.identify.explain(result)",
                  DeprecationWarning, stacklevel=3)
    return explain(result)


@explain.register
def _fit(result: FitResult) -> str:
    lines = [f"fit of material {result.material!r} ({result.convention} convention), "
             f"{sum(len(c) for c in result.curves)} points in {len(result.curves)} curve(s), "
             f"{result.residual_kind} residuals, loss {result.loss}"]
    lines.append(f"cost {result.cost:.6g}, {result.nfev} model evaluations, "
                 f"{'converged' if result.success else 'NOT converged'}: {result.message}")
    if result.residuals.size:
        rms = float(np.sqrt(np.mean(result.residuals**2)))
        unit = " (relative)" if result.residual_kind == "relative" else ""
        lines.append(f"rms residual {rms:.4g}{unit}")
    gof = result.goodness_of_fit
    if gof is not None:
        lines.append(f"goodness of fit ({gof.test}): {gof.message}")
    if result.calibration is not None:
        lines.append(result.calibration.describe())
    lines.append("")
    lines.append(f"{'parameter':<18} {'value':>14} {'stderr':>12} {'start':>14}  status")
    for e in result.parameters.values():
        lines.append(f"{e.name:<18} {format_value(e.value, e.unit):>14} "
                     f"{format_value(e.stderr):>12} {format_value(e.start):>14}  {_status(e)}")
    if result.derived:
        lines.append("")
        for n, (v, e, u) in result.derived.items():
            err = f" +- {e:.3g}" if e is not None else " (not determined)"
            lines.append(f"{n:<18} {format_value(v, u)}{err}")
    lines.append("")
    lines.append(f"singular values of the scaled Jacobian: "
                 f"{', '.join(f'{s:.3g}' for s in result.singular_values)}; numerical rank "
                 f"{result.rank} (tolerance {result.rank_tolerance:g} x largest)")
    lines.append("combinations:")
    lines.extend(f"  {c.describe()}" for c in result.combinations)
    if result.warnings:
        lines.append("")
        lines.extend(f"warning: {w}" for w in result.warnings)
    if result.suggestions:
        lines.append("")
        lines.extend(f"suggestion: {s}" for s in result.suggestions)
    return "\n".join(lines)


def _status(e) -> str:
    if e.identifiable:
        lo, hi = e.interval
        return f"identified (95 % interval {lo:.4g} to {hi:.4g})"
    if not e.determined:
        return ("not identifiable (represents a combination)" if e.fitted else
                "not identifiable (held at start)")
    return f"NOT identified: {e.verdict}"


@explain.register
def _joint(result: JointFitResult) -> str:
    """The estimates with their intervals and verdicts, and the fit per experiment."""
    lines = [f"joint fit of {len(result.experiments)} experiment(s): chi2 = {result.chi2:.4g} on {result.dof} "
             f"degrees of freedom (p = {result.p_value:.3g}; "
             f"{'consistent' if result.consistent else 'INCONSISTENT with the noise of the records'})"]
    for e in result.experiments:
        lines.append(f"  {e['name']}: {e['model']} modes {e['modes']}, H = {e['harmonics']}, "
                     f"{e['observations']} observations ({', '.join(e['record'])}), rms residual "
                     f"{e['rms']:.3g} standard errors")
    width = max(len(n) for n in result.labels)
    for n, e in result.parameters.items():
        err = "not determined" if e.stderr is None else f"+- {e.stderr:.3g}"
        lines.append(f"{n:<{width}}  {e.value:12.5g} {e.unit:<4} {err:<16} {e.status}")
    if not result.success:
        lines.append(result.message)
    return "\n".join(lines)


@explain.register
def _profile(result: ProfileResult) -> str:
    """Both intervals side by side."""
    pct = f"{100 * result.level:g} %"
    lines = [f"{'parameter':<18} {'linearised ' + pct:>30} {'profile likelihood ' + pct:>30}  credible"]
    for p in result.profiles.values():
        lin = "n/a" if p.linearised is None else f"{p.linearised[0]:.4g} to {p.linearised[1]:.4g}"
        ends = ["open" if v is None else f"{v:.4g}" for v in p.interval]
        lines.append(f"{p.name:<18} {lin:>30} {ends[0] + ' to ' + ends[1]:>30}  {'yes' if p.credible else 'no'}")
    if result.message:
        lines.append(result.message)
    return "\n".join(lines)


@explain.register
def _posterior(post: Posterior) -> str:
    """Samples, acceptance, and per parameter the mean and 95 % credible interval."""
    lines = [f"posterior: {post.samples.shape[0]} samples, acceptance {post.acceptance:.2f}"
             f"{'' if post.success else ' (' + post.message + ')'}"]
    for i, n in enumerate(post.names):
        lo, hi = post.interval(n)
        lines.append(f"  {n:18s} mean {post.samples[:, i].mean():.4g}, 95 % credible {lo:.4g} to {hi:.4g}")
    return "\n".join(lines)


@explain.register
def _design(result: DesignResult) -> str:
    """The ranking as a table, and for each parameter the best candidate or that none determines it."""
    def cell(v: float) -> str:
        return "not determined" if not np.isfinite(v) else f"{v:.3g}"

    width = max(len(s.candidate.name) for s in result.scores)
    head = f"{'rank':>4}  {'candidate':<{width}}  " + "  ".join(f"{n:>18}" for n in result.names)
    lines = [f"expected relative standard errors (noise {result.noise:g} relative, floor "
             f"{result.noise_floor:g} m per harmonic component; multi-harmonic balance H = {result.harmonics})",
             head]
    for i, s in enumerate(result.scores, 1):
        cells = "  ".join(f"{cell(s.relative[n]) if s.success else 'failed':>18}" for n in result.names)
        lines.append(f"{i:>4}  {s.candidate.name:<{width}}  {cells}")
    for n in result.names:
        best = result.best.get(n)
        unit = UNITS[n]
        if best is None:
            lines.append(f"{n}: no candidate determines it")
            continue
        s = next(sc for sc in result.scores if sc.candidate.name == best)
        verdict = ("determined" if s.relative[n] < 0.5 else
                   "not determined within reach (relative standard error >= 0.5: the 95 % interval includes zero)")
        lines.append(f"{n}: best {best!r}: standard error {s.stderr[n]:.3g} {unit} "
                     f"({cell(s.relative[n])} of {abs(s.nominal[n]):.4g} {unit}); {verdict}")
    lines += [f"failed: {s.candidate.name}: {s.message}" for s in result.scores if not s.success]
    return "\n".join(lines)

