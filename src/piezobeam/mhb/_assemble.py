"""From a continuation trace to a :class:`~piezobeam.mhb.result.SteadyPath`."""

from __future__ import annotations

import math

import numpy as np

from .bifurcation import detect, locate, point_tests
from .continuation import Counters
from .hill import GROWTH_TOLERANCE, hill_spectrum
from .output import harmonic_magnitudes, highest_share, peak_values
from .result import Bifurcation, SteadyPath

__all__ = ["Observer", "assemble"]


class Observer:
    """Per-point test functions (and Hill exponents when ``stability``) of a forced problem.

    Where Hill's matrix is large only the exponents near zero are computed (see
    :func:`~piezobeam.mhb.hill.floquet_exponents`); along the path the observer then keeps the
    growing exponents outside that disk (fast real ones of a localising state), taken from the
    full spectrum at the first point and wherever the sign of det dR/dx changes (a real
    exponent crossing zero) or, while some are carried, the number of growing exponents near
    zero changes (one entering or leaving the disk), and carries them to the following points
    while neither happens.
    """

    def __init__(self, problem, stability, damped=True):
        self.problem, self.stability, self.damped = problem, stability, damped
        self._det, self._growing, self._carried = None, 0, np.zeros(0, complex)

    def __call__(self, y, Gy, t_y, stability=None):
        omega, voltage = self.problem.state(y)
        b = self.problem.balance
        exps = None
        if self.stability if stability is None else stability:
            exps = self._exponents(b, Gy[:, : b.size], omega, y[: b.size], voltage, on_path=stability is None)
        return point_tests(Gy, t_y, exps, omega=omega)

    def _exponents(self, b, jac, omega, x, voltage, on_path):
        exps, info = hill_spectrum(b, jac, omega=omega, damped=self.damped, x=x, voltage=voltage)
        if not info.partial:
            return exps
        growing = int(np.sum(exps.real > GROWTH_TOLERANCE * omega))
        moved = growing != self._growing and self._carried.size > 0   # a carried one may have come inside
        self._growing = growing if on_path else self._growing
        if on_path and (self._det is None or info.det_sign != self._det or moved):
            full, _ = hill_spectrum(b, jac, omega=omega, damped=self.damped, x=x, voltage=voltage, full=True)
            self._det, self._growing = info.det_sign, growing
            self._carried = full[(full.real > GROWTH_TOLERANCE * omega) & (np.abs(full) >= omega)]
            return full
        return _merge(exps, self._carried)


def _merge(exps, carried):
    """``exps`` with the carried exponents it lacks in its NaN slots, sorted by descending real part."""
    known = exps[~np.isnan(exps)]
    extra = [c for c in carried if not np.any(np.abs(known - c) <= 1e-8 * abs(c))]
    out = np.concatenate([known, extra])[: exps.size]
    out = out[np.argsort(-out.real, kind="stable")]
    return np.concatenate([out, np.full(exps.size - out.size, np.nan + 0j)])


def _bifurcations(problem, trace, observer, settings, counters):
    found = []
    tests = trace.observations
    points = trace.points
    for kind, i in detect(tests):
        ya, yb = points[i], points[i + 1]
        s = problem.scale(ya)
        multipliers = kind in ("period_doubling", "neimark_sacker")
        y = locate(problem, ya, yb, trace.tangents[i], kind, (tests[i], tests[i + 1]),
                   lambda *a, m=multipliers: observer(*a, stability=m), s, settings, counters)
        located = y is not None
        y = y if located else 0.5 * (ya + yb)
        omega, voltage = problem.state(y)
        found.append(Bifurcation(kind=kind, frequency_hz=omega / (2 * math.pi), voltage_v=voltage,
                                 amplitude_m=problem.amplitude(y), index=i, located=located,
                                 coefficients=problem.balance.coefficients(y[: problem.balance.size])))
    return tuple(found)


def _strain(model, balance, coefficients):
    sampler = getattr(model, "peak_strain", None)
    if sampler is None or coefficients.shape[0] == 0:
        return np.full(coefficients.shape[0], np.nan)
    q = np.einsum("tm,pmn->ptn", balance.basis.synthesis, coefficients)
    P, N, n = q.shape
    return np.asarray(sampler(q.reshape(P * N, n)), dtype=float).reshape(P, N).max(axis=1)


def assemble(problem, trace, *, parameter, observer, settings, share_tolerance, stability, locate_bifurcations=True):
    """The SteadyPath of ``trace`` (locating its bifurcations when ``observer`` is given)."""
    b = problem.balance
    counters = Counters()
    bifs = (_bifurcations(problem, trace, observer, settings, counters)
            if observer is not None and locate_bifurcations and len(trace.points) > 1 else ())
    P = len(trace.points)
    X = np.array([y[: b.size] for y in trace.points]).reshape(P, b.basis.size, b.n)
    states = np.array([problem.state(y) for y in trace.points]).reshape(P, 2)
    out = X @ b.model.output
    exps = np.full((P, 2 * b.n), np.nan + 0j)
    if stability and P:
        exps = np.array([t.exponents for t in trace.observations])
    stable = (~np.any(exps.real > GROWTH_TOLERANCE * states[:, :1], axis=1) if stability
              else np.zeros(P, bool))
    mags = harmonic_magnitudes(out)
    nfev = trace.counters.nfev + counters.nfev
    return SteadyPath(
        parameter=parameter, harmonics=b.harmonics, frequency_hz=states[:, 0] / (2 * math.pi),
        voltage_v=states[:, 1], coefficients=X, output_coefficients=out, harmonics_m=mags,
        amplitude_m=mags[:, 1] if mags.shape[1] > 1 else np.zeros(P), peak_m=peak_values(out),
        peak_strain=_strain(b.model, b, X), stable=stable, exponents=exps,
        harmonic_share=highest_share(X, b.mass) if P else np.zeros(0), share_tolerance=float(share_tolerance),
        stability_computed=bool(stability), bifurcations=bifs, success=trace.ending.success,
        ending=trace.ending, message=trace.message, nfev=nfev, njev=nfev,
        steps=trace.counters.steps, rejected=trace.counters.rejected,
    )
