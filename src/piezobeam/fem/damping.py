"""The non-linear material damping (docs/damping.md) on the meshed beam, element by element.

The section's damping moment M_d = c_2 kappa^2 kappa' + c_3 kappa'^3
(:attr:`piezobeam.system.section.Section.damping_moment_law`), with kappa = B q and
kappa' = B v on every element, adds the force

    f_d(q, v) = int (c_2 kappa^2 kappa' + c_3 kappa'^3) B^T dx,

whose exact Jacobians are

    d f_d / d q = int 2 c_2 kappa kappa' B^T B dx,
    d f_d / d v = int (c_2 kappa^2 + 3 c_3 kappa'^2) B^T B dx,

and the dissipated power v . f_d = int (c_2 kappa^2 kappa'^2 + c_3 kappa'^4) dx >= 0.
kappa is linear on an element, so every integrand is a polynomial of degree 4 and three
Gauss points integrate it exactly.  This is the one home of the term: the Newmark
integration (:mod:`.steady`), the FE harmonic balance (:mod:`.balance`) and the engine's
FE model (:mod:`piezobeam.mhb.models.fem_damping`) all evaluate it here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .assembly import Assembler
from .hermite import curvature_matrix, gauss_rule

__all__ = ["MaterialDamping", "material_damping"]

GAUSS_POINTS = 3


@dataclass(frozen=True, eq=False)
class MaterialDamping:
    """f_d(q, v) of the module docstring and its element Jacobians.

    DOF vectors have shape (..., n) (free DOFs, m and rad; velocities m/s and rad/s).

    Attributes
    ----------
    assembler : Assembler
    curvature : ndarray, shape (n_elements, 3, 4)
        B at the Gauss points of every element, 1/m^2 and 1/m.
    c2, c3 : ndarray, shape (n_elements, 3)
        Quadrature weight (m) times the section's c_2 (N m^3 s) and c_3 (N m s^3).
    """

    assembler: Assembler = field(repr=False)
    curvature: np.ndarray = field(repr=False)
    c2: np.ndarray = field(repr=False)
    c3: np.ndarray = field(repr=False)
    _products: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        B = self.curvature  # B_i B_j at every point, row-major 4 x 4
        object.__setattr__(self, "_products", (B[..., :, None] * B[..., None, :]).reshape(B.shape[:2] + (16,)))

    def rates(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """kappa and kappa' at the Gauss points, each shape (..., n_elements, 3)."""
        qe, ve = self.assembler.gather(q), self.assembler.gather(v)
        return (np.einsum("egi,...ei->...eg", self.curvature, qe),
                np.einsum("egi,...ei->...eg", self.curvature, ve))

    def force(self, q, v) -> np.ndarray:
        """f_d(q, v), shape (..., n) (N and N m)."""
        k, kd = self.rates(q, v)
        moment = (self.c2 * k * k + self.c3 * kd * kd) * kd
        return self.assembler.vector(np.einsum("egi,...eg->...ei", self.curvature, moment))

    def power(self, q, v) -> np.ndarray:
        """v . f_d(q, v) = int (c_2 kappa^2 kappa'^2 + c_3 kappa'^4) dx, shape q.shape[:-1], W."""
        k, kd = self.rates(q, v)
        return np.sum((self.c2 * k * k + self.c3 * kd * kd) * kd * kd, axis=(-2, -1))

    def element_jacobians(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(d f_d / d q, d f_d / d v) per element, each shape (..., n_elements, 16) (row-major 4 x 4)."""
        k, kd = self.rates(q, v)
        dq = np.einsum("egk,...eg->...ek", self._products, 2 * self.c2 * k * kd)
        dv = np.einsum("egk,...eg->...ek", self._products, self.c2 * k * k + 3 * self.c3 * kd * kd)
        return dq, dv


def material_damping(model) -> MaterialDamping | None:
    """The non-linear material damping of ``model`` (a :class:`~piezobeam.fem.FEModel`), or None
    when every section has c_2 = c_3 = 0."""
    mesh = model.mesh
    laws = np.array([mesh.segments[s].section.damping_moment_law for s in mesh.segment_of])  # (ne, 2)
    if not laws.any():
        return None
    xi, w = gauss_rule(GAUSS_POINTS)
    h = mesh.lengths[:, None]
    weights = w[None, :] * h
    return MaterialDamping(model.assembler, curvature_matrix(xi[None, :], h),
                           weights * laws[:, :1], weights * laws[:, 1:])
