"""The forward model: measured curves predicted by the single-mode harmonic balance.

Each curve uses one mode k (its ``mode``, else the natural frequency nearest its
frequencies) with eq. (26) and the balance of section 4.3; the amplitude at x is
|Phi_k(x)| A.  Where the balance has several steady states, a measured amplitude is compared
with the *nearest stable branch*: a file records no sweep history, and the nearest stable
branch needs none, lets one file hold both sweep directions and coincides with continuation
whenever the data lie on the continued branch (docs/identification.md section 3).  A
backbone point is the reachable peak (:func:`piezobeam.hb.path.reachable_peak`): at a top of
the response, X = A^2 solves the quartic of :func:`piezobeam.hb.folds.top_function`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType, SimpleNamespace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ..hb.balance import curve_function
from ..hb.folds import top_function
from ..hb.oscillator import SingleModeOscillator
from ..hb.peaks import resonance_top

if TYPE_CHECKING:
    from .data import Curve
    from .kinds import CurveKind

__all__ = ["ForwardModel", "CurveSetup", "harmonic_balance_solver", "peak_response",
           "nearest_branch", "choose_mode", "root_sensitivity", "balance_function", "peak_function",
           "EQUATIONS"]

class Solver(Protocol):
    """``solver(coefficients, *, omega, voltage) -> (amplitude (n, B), stable (n, B))``."""

    def __call__(self, coefficients: SingleModeOscillator, *, omega, voltage) -> tuple: ...


def harmonic_balance_solver(coefficients: SingleModeOscillator, *, omega, voltage):
    """(A (n, B) of every branch, ascending and NaN-padded; stable (n, B)) of
    :func:`piezobeam.hb.harmonic_balance` at Omega (rad/s) and U0 (V), shape (n,) each.
    """
    from ..hb import harmonic_balance

    states = harmonic_balance(coefficients, omega=omega, voltage=voltage)
    return states.modal_amplitude, states.stable


def peak_response(coefficients: SingleModeOscillator, voltage):
    """(peak A, Omega at the peak) of the frequency response, shape (n,) each:
    :func:`piezobeam.hb.peaks.resonance_top` (NaN where there is no top, e.g. a runaway).
    """
    return resonance_top(coefficients, voltage)


def _coefficients(c, d, eps1, g, m, f, mu2=0.0, mu3=0.0):
    """The attributes the hb equations read, as given (complex for complex steps)."""
    return SimpleNamespace(c=c, d=d, eps1=eps1, g=g, m=m, f=f, mu2=mu2, mu3=mu3)


def balance_function(X, c, d, eps1, g, m, f, omega, voltage, mu2=0.0, mu3=0.0):
    """G = X (K^2 Q^2 + D^2 P^2) - P^2 Q^2 of eq. (31), zero on a steady state
    (:func:`piezobeam.hb.balance.curve_function`; D includes the non-linear damping).
    """
    return curve_function(_coefficients(c, d, eps1, g, m, f, mu2, mu3), voltage, X, omega_squared=omega**2)


def peak_function(X, c, d, eps1, g, m, f, omega, voltage, mu2=0.0, mu3=0.0):
    """The quartic of the resonance peak (:func:`piezobeam.hb.folds.top_function`); ``omega``,
    mu2, mu3 unused.
    """
    return top_function(_coefficients(c, d, eps1, g, m, f), voltage, X)


#: Name -> the equation F(X, c, d, eps1, g, m, f, omega, voltage) = 0 a root X solves.
EQUATIONS = MappingProxyType({"balance": balance_function, "peak": peak_function})


def root_sensitivity(equation, k: SingleModeOscillator, X, omega, voltage) -> np.ndarray:
    """dX/d(d, c, eps1, g, mu2, mu3) (n, 6) of a root X of the balance or peak ``equation`` (a
    name of :data:`EQUATIONS` or the function): -dF/dtheta / dF/dX by complex steps.
    """
    F = EQUATIONS[equation] if isinstance(equation, str) else equation
    args = {"X": np.asarray(X, float), "c": k.c, "d": k.d, "eps1": k.eps1, "g": k.g,
            "mu2": getattr(k, "mu2", 0.0), "mu3": getattr(k, "mu3", 0.0)}
    rest = (k.m, k.f, np.asarray(omega, float), np.asarray(voltage, float))

    xmax = float(np.nanmax(args["X"])) if np.isfinite(args["X"]).any() else 1.0
    xmax = xmax if xmax > 0 else 1.0
    ref = {"X": xmax, "c": abs(k.c), "d": abs(k.d) or 1e-3 * np.sqrt(k.m * k.c),
           "eps1": abs(k.eps1) or k.c / xmax, "g": abs(k.g) or abs(k.f) / xmax}
    ref["mu2"] = abs(args["mu2"]) or ref["d"] / xmax
    ref["mu3"] = abs(args["mu3"]) or ref["d"] * k.m / (k.c * xmax)

    def partial(name):
        # complex step: F is a low-degree polynomial, the error is O(h^2) relative
        h = 1e-8 * ref[name]
        shifted = dict(args)
        shifted[name] = args[name] + 1j * h
        return np.imag(F(shifted["X"], shifted["c"], shifted["d"], shifted["eps1"], shifted["g"], *rest,
                         mu2=shifted["mu2"], mu3=shifted["mu3"])) / h

    dx = partial("X")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([-partial(n) / dx for n in ("d", "c", "eps1", "g", "mu2", "mu3")], axis=-1)


def nearest_branch(branches, stable, measured):
    """The branch amplitude (of ``branches`` (n, B), NaN-padded) nearest each measurement,
    preferring stable branches; NaN where there is none.
    """
    finite = np.isfinite(branches)
    pool = np.where((stable & finite).any(axis=1, keepdims=True), stable & finite, finite)
    distance = np.where(pool, np.abs(np.nan_to_num(branches) - measured[:, None]), np.inf)
    pick = np.argmin(distance, axis=1)
    value = np.take_along_axis(branches, pick[:, None], axis=1)[:, 0]
    return np.where(pool.any(axis=1), value, np.nan)


def choose_mode(curve: Curve, natural_frequencies_hz) -> int:
    """0-based mode of a curve: its own ``mode``, else the nearest natural frequency."""
    if curve.mode is not None:
        return curve.mode - 1
    f = float(np.median(curve.frequency_hz))
    return int(np.argmin(np.abs(np.log(np.asarray(natural_frequencies_hz) / f))))


@dataclass(frozen=True, eq=False)
class CurveSetup:
    """A curve with its mode (0-based) and |Phi_k(x)| at each of its points, shape (n,)."""

    curve: Curve
    mode: int
    shape: np.ndarray

    @property
    def kind(self) -> CurveKind:
        """The curve's kind (:mod:`piezobeam.identify.kinds`)."""
        return self.curve.curve_kind


@dataclass(frozen=True, eq=False)
class ForwardModel:
    """Predicts every curve from the single-mode coefficients; ``solver(coefficients, *, omega,
    voltage) -> (amplitude (n, B), stable (n, B))``, default :func:`harmonic_balance_solver`.
    """

    setups: tuple
    solver: Solver = harmonic_balance_solver

    #: The single-mode coefficients the fundamental-harmonic balance depends on: q p^2 and
    #: h p U give only a constant and the 2 Omega harmonic (piezobeam.hb.balance); mu2 and
    #: mu3 are the non-linear damping.
    coefficients_used = ("d", "c", "eps1", "g", "mu2", "mu3")

    @classmethod
    def build(cls, curves: Sequence[Curve], modes: Sequence[int], modal, solver=None) -> ForwardModel:
        """Setups from curves, their 0-based modes and the shape functions ``modal``."""
        setups = []
        for curve, k in zip(curves, modes):
            shape = np.abs(np.asarray(modal.shapes(np.asarray(curve.point, float), 0))[k])
            setups.append(CurveSetup(curve, int(k), shape))
        return cls(tuple(setups), solver or harmonic_balance_solver)

    @property
    def modes(self) -> tuple:
        return tuple(sorted({s.mode for s in self.setups}))

    def predict(self, coefficients: dict) -> list[np.ndarray]:
        """Model amplitude (m) matched to each measured point, one array per curve."""
        return [self.predict_curve(s, coefficients[s.mode]) for s in self.setups]

    def predict_curve(self, setup: CurveSetup, k: SingleModeOscillator) -> np.ndarray:
        """Model amplitude (m) at the points of one curve, shape (n,)."""
        return setup.kind.predict(k, setup.shape, setup.curve, self.solver)

    def sensitivities(self, coefficients: dict) -> tuple[list, list]:
        """Predictions (n,) and d(amplitude)/d(:attr:`coefficients_used`) (n, 6) of each curve's
        mode (0 where the prediction is NaN).
        """
        preds, ders = [], []
        for s in self.setups:
            a = self.predict_curve(s, coefficients[s.mode])
            X = (a / s.shape) ** 2
            dX = s.kind.sensitivity(coefficients[s.mode], X, s.curve)
            with np.errstate(divide="ignore", invalid="ignore"):
                dA = s.shape[:, None] * dX / (2.0 * np.sqrt(X))[:, None]
            preds.append(a)
            ders.append(np.where(np.isfinite(dA), dA, 0.0))
        return preds, ders

    def branches(self, setup: CurveSetup, k: SingleModeOscillator, *, voltage, omega):
        """Every branch (m) and its stability (n, B) at the given (U0, Omega), for drawing."""
        return setup.kind.branches(k, float(np.median(setup.shape)), voltage, omega, self.solver)
