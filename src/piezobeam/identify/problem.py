"""An identification problem: system, curves, modes computed once, and the residuals.

The modes depend neither on the fitted parameters nor (as shapes) on a frequency scale, so
each residual evaluation costs one balance solve per curve on the coefficients of
:class:`.coefficients.CoefficientTemplates`.  Residuals: ``relative`` (default), (model -
data) / max(data, 1e-3 max(data of the curve)), for a relative measurement error;
``absolute``, (model - data) / max(all data).  A point without a model steady state (a
runaway backbone) gets ``PENALTY``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import DataError, PiezobeamError
from ..system import PiezoBeam
from .coefficients import CoefficientTemplates
from .data import Curve
from .forward import ForwardModel, choose_mode
from .statistics import central_jacobian

__all__ = ["Problem", "RESIDUALS", "PENALTY", "fitted_material_name", "modes_for", "check_points"]

RESIDUALS = ("relative", "absolute")
PENALTY = 10.0
_MAX_MODES = 24


def fitted_material_name(system: PiezoBeam, name: str | None) -> str:
    """``name`` checked, or the only piezoelectric material the patches use."""
    known = [m.name for m in system.materials]
    if name is not None:
        if name not in known:
            raise PiezobeamError(f"unknown material {name!r}; the system defines {', '.join(known) or 'none'}")
        return name
    used = {p.material for p in system.patches}
    piezo = [m.name for m in system.materials if m.name in used and m.is_piezoelectric]
    if len(piezo) == 1:
        return piezo[0]
    if not piezo:
        raise PiezobeamError("the system has no piezoelectric patch material to identify")
    raise PiezobeamError(f"several piezoelectric materials ({', '.join(piezo)}); choose one")


def check_points(system: PiezoBeam, curves: Sequence[Curve]) -> None:
    """Check that every measurement point of ``curves`` lies on the beam: DataError ``file:line:
    point: ...`` for a curve read from a file, PiezobeamError naming a synthetic curve.
    """
    for curve in curves:
        if _off_beam(system, curve.point) is None:
            continue
        for x, line in zip(curve.point, curve.lines):
            err = _off_beam(system, float(x))
            if err is None:
                continue
            if curve.source == "<synthetic>":
                raise PiezobeamError(f"curve {curve.name!r}, row {int(line)}: {err}")
            raise DataError(f"{curve.source}:{int(line)}: {err}")


def _off_beam(system: PiezoBeam, x):
    """None if ``x`` lies on the beam, else the error saying why not."""
    try:
        system.check_point(x, "point")
    except PiezobeamError as err:
        return err
    return None


def modes_for(system: PiezoBeam, curves: Sequence[Curve], modal=None):
    """Exact modes (ModalResult) enough to cover every curve's mode and frequency."""
    needed = max([c.mode for c in curves if c.mode] + [1])
    free = [float(np.max(c.frequency_hz)) for c in curves if not c.mode]
    top = max([float(np.max(c.frequency_hz)) for c in curves])
    if modal is not None:
        if len(modal.omega) < needed:
            raise PiezobeamError(f"the modes given hold {len(modal.omega)} mode(s); mode {needed} is needed")
        if free and max(free) > 1.5 * modal.frequencies_hz[-1]:
            raise PiezobeamError(f"the modes given reach {modal.frequencies_hz[-1]:.5g} Hz; a curve at "
                                 f"{max(free):.5g} Hz without a mode column needs more of them")
        return modal
    from ..modal import exact_modes

    count = max(needed, 3)
    modal = exact_modes(system, count)
    while modal.frequencies_hz[-1] < 1.5 * top and count < _MAX_MODES:
        count = min(2 * count, _MAX_MODES)
        modal = exact_modes(system, count)
    if free and max(free) > 1.5 * modal.frequencies_hz[-1]:
        curve = next(c for c in curves if not c.mode and float(np.max(c.frequency_hz)) == max(free))
        where = "frequency_hz" if curve.source == "<synthetic>" else f"curve {curve.name!r}"
        raise PiezobeamError(f"{where}: {max(free):.6g} Hz lies beyond the modes the single-mode model "
                             f"resolves (at most 1.5 x mode {len(modal.omega)} at "
                             f"{modal.frequencies_hz[-1]:.6g} Hz); give a frequency near one of the "
                             f"first {_MAX_MODES} natural frequencies")
    return modal


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything fixed during a fit; ``frequency_scale`` s0 is applied to the stiffness of
    ``system`` on top (1 unless a natural frequency was set).
    """

    system: PiezoBeam
    material: str
    curves: tuple
    modal: object
    templates: CoefficientTemplates
    forward: ForwardModel
    residual_kind: str = "relative"
    frequency_scale: float = 1.0

    @classmethod
    def build(cls, system: PiezoBeam, curves, material: str | None = None, modal=None, solver=None,
              residuals: str = "relative") -> Problem:
        """Modes, mode choice per curve and coefficient templates (module docstring)."""
        if isinstance(curves, Curve):
            curves = (curves,)
        curves = tuple(curves)
        if not curves:
            raise PiezobeamError("no measured curves to fit")
        if residuals not in RESIDUALS:
            raise PiezobeamError(f"unknown residuals {residuals!r}; expected one of {', '.join(RESIDUALS)}")
        material = fitted_material_name(system, material)
        check_points(system, curves)
        modal = modes_for(system, curves, modal)
        modes = [choose_mode(c, modal.frequencies_hz) for c in curves]
        templates = CoefficientTemplates.build(system, material, modes, modal)
        forward = ForwardModel.build(curves, modes, modal, solver)
        return cls(system, material, curves, modal, templates, forward, residuals)

    def with_frequency_scale(self, s: float) -> Problem:
        """The same problem with the stiffness scaled by s^2 beforehand."""
        return replace(self, frequency_scale=float(s))

    @property
    def data(self) -> np.ndarray:
        """All measured amplitudes, m, shape (N,)."""
        return np.concatenate([c.amplitude for c in self.curves])

    @property
    def strain_reference(self) -> float:
        """S_ref: the largest ceramic strain in the data, estimated with the linear shapes."""
        per_p = dict(zip(self.templates.modes, self.templates.strain_per_unit_p))
        values = [np.max(s.curve.amplitude / np.maximum(s.shape, 1e-300)) * per_p[s.mode]
                  for s in self.forward.setups]
        value = float(np.nanmax(values)) if np.any(np.isfinite(values)) else np.nan
        return value if np.isfinite(value) and value > 0 else 1e-4

    def natural_frequency(self, mode: int, s: float = 1.0) -> float:
        """sqrt(c/m) of a 0-based mode among the templates', rad/s, at total scale s0 s."""
        i = self.templates.modes.index(mode)
        return float(self.templates.natural_frequencies(self.frequency_scale * s)[i])

    def coefficients(self, mu, alpha, beta, s=1.0, losses=None) -> dict:
        """Single-mode coefficients of every used mode (see CoefficientTemplates)."""
        return self.templates.coefficients(mu, alpha, beta, self.frequency_scale * s, losses)

    def coefficient_values(self, mu, alpha, beta, s=1.0, losses=None) -> dict:
        """The same as arrays over ``templates.modes``, unvalidated (CoefficientTemplates.values)."""
        return self.templates.values(mu, alpha, beta, self.frequency_scale * s, losses)

    def predictions(self, space, x) -> list[np.ndarray]:
        """Model amplitude (m) of every curve at fit vector x of ``space``."""
        return self.forward.predict(self.coefficients(*space.model_inputs(space.values(x))))

    @property
    def denominators(self) -> np.ndarray:
        """What each residual divides by (module docstring), shape (N,)."""
        top = max(float(np.max(c.amplitude)) for c in self.curves) or 1.0
        parts = []
        for c in self.curves:
            if self.residual_kind == "relative":
                parts.append(np.maximum(c.amplitude, 1e-3 * (float(np.max(c.amplitude)) or 1.0)))
            else:
                parts.append(np.full(len(c), top))
        return np.concatenate(parts)

    def residuals_of(self, predictions) -> np.ndarray:
        """Residual vector (module docstring), shape (N,)."""
        r = (np.concatenate(predictions) - self.data) / self.denominators
        return np.where(np.isfinite(r), r, PENALTY)

    def residual_function(self, space):
        """x -> residual vector for ``space``."""
        return lambda x: self.residuals_of(self.predictions(space, x))

    def coefficient_jacobian(self, space, x, step: float = 1e-6) -> dict:
        """d(d, c, eps1, g, mu2, mu3)/dx (6, p) of every mode by central differences, exact up to
        rounding (the coefficients are affine in mu, alpha, beta and quadratic in s); unvalidated
        values, so a step below alpha = 0 is fine.
        """
        names, modes = self.forward.coefficients_used, self.templates.modes

        def flat(xx):
            v = self.coefficient_values(*space.model_inputs(space.values(xx)))
            return np.concatenate([v[n] for n in names])

        J = central_jacobian(flat, x, step=step).reshape(len(names), len(modes), -1)
        return {k: J[:, j] for j, k in enumerate(modes)}

    def jacobian(self, space, x) -> np.ndarray:
        """d(residuals)/dx by implicit differentiation of the balance, shape (N, p)."""
        co = self.coefficients(*space.model_inputs(space.values(x)))
        preds, ders = self.forward.sensitivities(co)
        dtheta = self.coefficient_jacobian(space, x)
        rows = [d @ dtheta[s.mode] for s, d in zip(self.forward.setups, ders)]
        return np.concatenate(rows) / self.denominators[:, None]

    def structural_rows(self, space, x, generic: bool = True) -> tuple[np.ndarray, list]:
        """Row-normalised Jacobian of the single-mode coefficients at a generic point near x
        (at x itself when not ``generic``), vanishing rows dropped, and the (coefficient,
        1-based mode) of each row."""
        lo, hi = space.x_bounds
        x = np.asarray(x, float)
        point = np.clip(np.where(np.abs(x) < 1e-3, np.where(x < 0, -0.7, 0.7), x) if generic else x, lo, hi)
        dtheta = self.coefficient_jacobian(space, point)
        J = np.concatenate([dtheta[k] for k in self.templates.modes])
        labels = [(c, k + 1) for k in self.templates.modes for c in self.forward.coefficients_used]
        norm = np.linalg.norm(J, axis=1)
        keep = norm > 0
        return J[keep] / norm[keep, None], [lab for lab, k in zip(labels, keep) if k]
