"""Predictions of a system for measured curves: validation (the paper's Fig. 4 check)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..results import freeze_arrays
from ..system import PiezoBeam
from .coefficients import nonlinear_scalars
from .data import Curve
from .problem import Problem

__all__ = ["Validation", "validate", "predict", "model_coefficients"]


@dataclass(frozen=True, eq=False)
class Validation:
    """A measured ``curve`` against the ``prediction`` (m) of a (fitted) system on the 1-based
    ``mode``, and the model on a fine grid for drawing (``model_abscissa``; every branch and
    its stability, shape (M, B)).
    """

    curve: Curve
    prediction: np.ndarray
    mode: int
    model_abscissa: np.ndarray
    model_amplitude: np.ndarray
    model_stable: np.ndarray

    def __post_init__(self) -> None:
        freeze_arrays(self)

    @property
    def relative_error(self) -> np.ndarray:
        """(prediction - data) / data, shape (n,)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return (self.prediction - self.curve.amplitude) / self.curve.amplitude

    @property
    def rms_relative_error(self) -> float:
        e = self.relative_error
        e = e[np.isfinite(e)]
        return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")

    def plot(self, ax=None):
        """Prediction against data; returns the Axes."""
        from .plots import plot_validation

        return plot_validation(self, ax)


def _covers(modal, curve: Curve) -> bool:
    if modal is None:
        return False
    if curve.mode is not None:
        return len(modal.omega) >= curve.mode
    return modal.frequencies_hz[-1] >= 1.2 * float(np.max(curve.frequency_hz))


def model_coefficients(problem: Problem, system: PiezoBeam) -> dict:
    """Single-mode coefficients of ``system`` for every mode of ``problem``."""
    mu = nonlinear_scalars(system.material(problem.material))
    return problem.coefficients(mu, system.damping.alpha, system.damping.beta)


def predict(system: PiezoBeam, curve: Curve, *, material=None, modal=None, solver=None) -> np.ndarray:
    """Model amplitude (m) of ``system`` at the points of ``curve`` (the nearest stable branch);
    ``modal`` the modes of ``system`` (recomputed if they do not cover the curve).
    """
    return validate(system, curve, material=material, modal=modal, solver=solver).prediction


def validate(system: PiezoBeam, curve: Curve, *, material=None, modal=None, solver=None,
             points: int = 200) -> Validation:
    """Predict ``curve`` with ``system``, keeping the model on a fine grid for plotting."""
    problem = Problem.build(system, (curve,), material, modal if _covers(modal, curve) else None,
                            solver)
    co = model_coefficients(problem, system)
    setup = problem.forward.setups[0]
    prediction = problem.forward.predict(co)[0]
    grid, voltage, omega = setup.kind.grid(curve, points)
    amp, stable = problem.forward.branches(setup, co[setup.mode], voltage=voltage, omega=omega)
    return Validation(curve, prediction, setup.mode + 1, grid, amp, stable)
