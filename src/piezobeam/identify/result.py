"""What a fit returns: estimates, statistics, identifiability, the fitted system."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..results import ResultMixin, Status, json_value
from ..system import PiezoBeam
from .data import Curve
from .goodness import GoodnessOfFit

if TYPE_CHECKING:
    from .validate import Validation

__all__ = ["Estimate", "Combination", "Calibration", "FitResult"]


@dataclass(frozen=True)
class Estimate:
    """One parameter, SI.

    ``stderr`` and ``interval`` (95 %) are None unless ``determined`` (the rank analysis);
    ``identifiable`` is the verdict (determined, a fit consistent with the noise, an interval
    that excludes zero and spans at most a factor 10: :mod:`.goodness`), ``verdict`` why not;
    ``fitted`` False when held at its start.
    """

    name: str
    value: float
    stderr: float | None
    start: float
    unit: str
    identifiable: bool
    fitted: bool = True
    determined: bool | None = None
    interval: tuple | None = None
    verdict: str = ""

    @property
    def status(self) -> str:
        """One phrase: ``identified``, or why not."""
        return "identified" if self.identifiable else f"not identified: {self.verdict}"

    @property
    def relative_stderr(self) -> float | None:
        return None if self.stderr is None or self.value == 0 else abs(self.stderr / self.value)

    def to_dict(self) -> dict:
        """Plain data (docs/json.md); NaN and inf become None."""
        return json_value({"value": self.value, "stderr": self.stderr, "start": self.start, "unit": self.unit,
                           "identifiable": self.identifiable, "fitted": self.fitted, "determined": self.determined,
                           "interval_95": self.interval, "status": self.status})


@dataclass(frozen=True)
class Combination:
    """A direction of the scaled parameter space (``weights`` by name, in x = value / scale), its
    singular value, whether it is ``determined`` (above the rank tolerance) with ``stderr``, and
    in words: ``text`` the weights, ``acts_on`` the single-mode coefficients it moves."""

    weights: dict
    singular_value: float
    determined: bool
    stderr: float | None
    text: str
    acts_on: str

    def describe(self) -> str:
        state = "determined" if self.determined else "NOT determined (null space)"
        err = f", standard error {self.stderr:.3g}" if self.stderr is not None else ""
        acts = f"; acts on {self.acts_on}" if self.acts_on else ""
        return f"{self.text} [singular value {self.singular_value:.3g}, {state}{err}]{acts}"


@dataclass(frozen=True)
class Calibration:
    """The frequency calibration of the linear model: the 1-based ``mode``, its natural frequency
    before and after (Hz), the scale s (stiffness x s^2, realised as E_b, E_c^(0) x s^2 and
    d31^(0) / s^2 with gamma0..gamma2 kept), ``fitted`` (else set) and the ``stderr`` of the
    calibrated frequency when fitted."""

    mode: int
    model_frequency_hz: float
    natural_frequency_hz: float
    scale: float
    fitted: bool
    stderr: float | None = None

    def describe(self) -> str:
        how = "fitted" if self.fitted else "set"
        err = f" +- {self.stderr:.3g}" if self.stderr is not None else ""
        return (f"linear model calibrated ({how}): mode {self.mode} natural frequency "
                f"{self.model_frequency_hz:.5g} Hz -> {self.natural_frequency_hz:.5g}{err} Hz "
                f"(stiffness x {self.scale**2:.6g})")


@dataclass(frozen=True, eq=False)
class FitResult(ResultMixin):
    """Result of :func:`piezobeam.identify.fit`, after scipy's ``OptimizeResult``.

    Attributes
    ----------
    x : ndarray, shape (p,)
        The value of every parameter asked for, SI, in the order of ``parameters``.
    success, status, message, nfev, cost
        Of the least squares (cost 0.5 sum(loss(r^2))); ``nfev`` counts every residual and
        Jacobian evaluation of all starts and refits.
    parameters : dict
        name -> :class:`Estimate`.
    correlation : ndarray, shape (p, p)
        NaN for parameters not determined individually.
    singular_values, rank, rank_tolerance, scales, combinations
        The identifiability analysis of the column-scaled Jacobian (:mod:`.statistics`):
        determined directions first, then the null space.
    identifiable : tuple of str
        The names whose :attr:`Estimate.identifiable` verdict holds.
    derived : dict
        name -> (value, stderr or None, unit): ``gamma2`` (eq. 9), ``damping_ratio_K``.
    residuals : ndarray, shape (N,)
        Per ``residual_kind``; ``predictions`` the model amplitude (m) per curve.
    system : PiezoBeam
        The fitted system.
    start_costs, alternatives
        Final cost from each start; other starts' solutions that fit as well but lie elsewhere.
    goodness_of_fit : GoodnessOfFit or None
    """

    parameters: dict
    correlation: np.ndarray
    singular_values: np.ndarray
    rank: int
    rank_tolerance: float
    scales: dict
    identifiable: tuple
    combinations: tuple
    derived: dict
    cost: float
    nfev: int
    success: bool
    message: str
    residuals: np.ndarray
    residual_kind: str
    loss: str
    convention: str
    material: str
    system: PiezoBeam
    curves: tuple
    predictions: tuple
    calibration: Calibration | None = None
    warnings: tuple = ()
    suggestions: tuple = ()
    start_costs: tuple = ()
    alternatives: tuple = ()
    goodness_of_fit: GoodnessOfFit | None = None
    context: dict | None = field(default=None, repr=False)

    _counters = ("nfev",)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    @property
    def x(self) -> np.ndarray:
        x = np.array([e.value for e in self.parameters.values()], float)
        x.setflags(write=False)
        return x

    @property
    def not_identifiable(self) -> tuple:
        return tuple(n for n in self.parameters if n not in self.identifiable)

    @property
    def values(self) -> dict:
        return {n: e.value for n, e in self.parameters.items()}

    @property
    def stderr(self) -> dict:
        return {n: e.stderr for n, e in self.parameters.items()}

    def predict(self, curve: Curve) -> np.ndarray:
        """Amplitude (m) the fitted system predicts at the points of ``curve``."""
        return self.validate(curve).prediction

    def validate(self, curve: Curve) -> Validation:
        """:func:`piezobeam.identify.validate` of the fitted system, on the fit's modes."""
        from .validate import validate

        ctx = self.context or {}
        return validate(self.system, curve, material=self.material, modal=ctx.get("modal"),
                        solver=ctx.get("solver"))

    def held_fit(self, name: str, value: float, start: dict | None = None, starts: int = 1, *,
                 tolerance: float = 1e-10) -> tuple[float, dict]:
        """The sum of squared residuals with ``name`` held at ``value`` (SI), the other fitted
        parameters re-fitted (from ``start``, name -> value, else from the system's values, with
        ``starts`` starting points), and their solution (a profile's grid point)."""
        from .coefficients import scale_stiffness
        from .fit import fit
        from .parameters import FREQUENCY_SCALE, with_value
        from .problem import Problem
        from .validate import model_coefficients

        calibrated = self.calibration is not None and self.calibration.fitted
        system = scale_stiffness(self.system, 1.0 / self.values[FREQUENCY_SCALE]) if calibrated else self.system
        if name == FREQUENCY_SCALE:
            system = scale_stiffness(system, value)
        else:
            system = with_value(system, self.material, name, value)
        others = [n for n, e in self.parameters.items() if e.fitted and n != name]
        modal = (self.context or {}).get("modal")
        if not others:  # nothing left to fit: the cost at the value
            problem = Problem.build(system, self.curves, self.material, modal, residuals=self.residual_kind)
            r = problem.residuals_of(problem.forward.predict(model_coefficients(problem, system)))
            return float(r @ r), {}
        gof = self.goodness_of_fit
        sub = fit(system, self.curves, [n for n in others if n != FREQUENCY_SCALE], material=self.material,
                  start=None if start is None else {n: start[n] for n in others}, residuals=self.residual_kind,
                  starts=starts, modal=modal, tolerance=tolerance,
                  noise=gof.noise if gof is not None and gof.noise_stated else None,
                  calibrate_frequency=FREQUENCY_SCALE in others)
        return float(sub.residuals @ sub.residuals), {n: sub.values[n] for n in others}

    def to_dict(self) -> dict[str, Any]:
        """Plain data (docs/identification.md section 7); NaN and inf become None."""
        rms = np.sqrt(np.mean(self.residuals**2)) if self.residuals.size else None
        return json_value({
            "parameters": self.parameters, "correlation": self.correlation,
            "identifiable": self.identifiable, "not_identifiable": self.not_identifiable,
            "combinations": [c.describe() for c in self.combinations],
            "derived": {n: {"value": v, "stderr": e, "unit": u} for n, (v, e, u) in self.derived.items()},
            "singular_values": self.singular_values, "rank": self.rank, "rank_tolerance": self.rank_tolerance,
            "scales": self.scales, "cost": self.cost, "nfev": self.nfev, "success": self.success,
            "status": self.status, "message": self.message, "convention": self.convention,
            "material": self.material, "residuals": self.residual_kind, "loss": self.loss, "rms_residual": rms,
            "calibration": None if self.calibration is None else vars(self.calibration),
            "warnings": self.warnings, "suggestions": self.suggestions, "start_costs": self.start_costs,
            "alternatives": [dict(a) for a in self.alternatives],
            "curves": [{"name": c.name, "kind": c.kind, "points": len(c), "source": c.source} for c in self.curves],
            "goodness_of_fit": self.goodness_of_fit})

    def to_json(self, indent: int = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def summary(self) -> str:
        """Deprecated: :func:`piezobeam.identify.explain` of the result (the text the CLI prints)."""
        from .explain import deprecated_summary

        return deprecated_summary(self)

    def plot(self, ax: Any = None) -> Any:
        """The residuals of every curve against its swept quantity; returns the Axes."""
        from .plots import plot_residuals

        return plot_residuals(self, ax)

    def plot_overview(self, fig: Any = None) -> Any:
        """Data against the fitted model, one panel per curve, above the residuals; the Figure."""
        from .plots import plot_fit

        return plot_fit(self, fig)
