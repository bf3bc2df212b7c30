"""The non-linear material damping (docs/damping.md) as a term of the FE steady model.

The damping force f_d(q, v) = int (c_2 kappa^2 kappa' + c_3 kappa'^3) B^T dx and its exact
Jacobians are evaluated element by element by :class:`piezobeam.fem.damping.MaterialDamping`
(the same code the Newmark integration uses); :class:`MaterialDampingTerm` puts them on the
steady model's banded pattern and is summed on it by :func:`.fem_terms.compose`
(rates = 1: the force depends on the velocity).  :func:`piezobeam.mhb.models.fem_model`
adds it whenever a section of the beam has c_2 or c_3 non-zero.  The damping is
dissipative, so the composed model's ``conservative_force`` leaves it out (backbones are
unchanged).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import PiezobeamError
from .fem_terms import compose

__all__ = ["MaterialDampingTerm", "damped_fem_model"]


@dataclass(frozen=True, eq=False)
class MaterialDampingTerm:
    """f_d(q, v) on the FE steady model's pattern (a term of :mod:`.fem_terms`).

    Attributes
    ----------
    loss : piezobeam.fem.damping.MaterialDamping
        The element-by-element evaluation (its ``c2``, ``c3``: quadrature weight times the
        section's c_2, N m^3 s, and c_3, N m s^3, at three Gauss points per element).
    rates, degree, dense, dissipative, stiffness
        1, 3, False, True, None.
    """

    loss: Any = field(repr=False)
    entries: np.ndarray = field(repr=False)
    scatter: Any = field(repr=False)
    rates: int = 1
    degree: int = 3
    dense: bool = False
    dissipative: bool = True
    stiffness: None = None

    def _velocity(self, v):
        if v is None:
            raise PiezobeamError("this FE model has non-linear material damping (strain_damping_2, "
                                 "rate_damping_3): its force depends on the velocity; the solver must "
                                 "pass v (rates = 1 of the engine protocol)")
        return np.asarray(v, dtype=float)

    def _on_pattern(self, element_values: np.ndarray) -> np.ndarray:
        """Element matrices (N, ne, 16) assembled on the pattern, shape (N, nnz)."""
        flat = element_values.reshape(len(element_values), -1)[:, self.entries]
        return np.asarray(flat @ self.scatter)

    def force(self, q, u, v, a=None) -> np.ndarray:
        """f_d(q, v), shape (N, n) (N and N m)."""
        return self.loss.force(q, self._velocity(v))

    def power(self, q, v) -> np.ndarray:
        """v . f_d(q, v) >= 0, shape (N,), W."""
        return self.loss.power(q, self._velocity(v))

    def jacobians(self, q, u, v, a=None):
        """(d f_d / d q, d f_d / d v, None) on the pattern, each (N, nnz)."""
        dq, dv = self.loss.element_jacobians(q, self._velocity(v))
        return self._on_pattern(dq), self._on_pattern(dv), None

    def force_voltage(self, q, u, v=None, a=None) -> None:
        """None: the damping does not depend on u."""
        return None


def damped_fem_model(base):
    """``base`` (an FEMSteadyModel) with the non-linear material damping of its sections, or
    ``base`` itself when every section has c_2 = c_3 = 0."""
    loss = base.fe_model.material_damping
    if loss is None:
        return base
    return compose(base, (MaterialDampingTerm(loss, base._entries, base._scatter),))
