"""The inextensible beam on the finite elements: the second discretisation of :mod:`.inextensible`.

The energies of :mod:`.inextensible` hold for any transverse field; on the Hermite
interpolation of the meshed beam (piezobeam.fem), w' = N' q and w'' = B q at the Gauss
points of every element, they are evaluated point by point instead of through n^4 tensors:

- curvature: V = 1/2 int EI w''^2 w'^2 dx, force int EI (w'^2 w'' B + w''^2 w' N') dx;
- voltage:   +U/2 int m_01 w'' w'^2 dx (the voltage's moment on the corrected curvature);
- inertia:   T_u = 1/2 int rho_A (q.Psi(x).v)^2 dx, Psi(x) = int_{x_a}^x N'^T N' ds from the
  axially held end x_a, and Lagrange's equations give the force
  int rho_A Psi q (q.Psi.a + v.Psi.v) dx (the q^2 q'' and q q'^2 terms).

Six Gauss points per element integrate all three exactly (rho_A Psi Psi is of degree 10 on
an element, the curvature terms of degree 6); Psi at the points comes from
:func:`.inextensible.cumulative_products` with a nested rule of the same order.
:class:`InextensibleTerm` is summed on the FE steady model of the geometrically linear beam
by :func:`piezobeam.mhb.models.fem_terms.compose` (rates = 2 of the engine protocol), beside
the non-linear material damping of a lossy system, so that the Ritz and the FE backbones of
an axially free beam can be compared.  Its Jacobians are dense: meshes of tens of elements.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ..mhb.models._arrays import frozen
from ..mhb.models.fem_terms import FETermModel, compose
from ..system.model import PiezoBeam
from .fe import linear_fe_at_gauss_points
from .inextensible import cumulative_products

__all__ = ["InextensibleTerm", "fe_inextensible_model"]

GAUSS_POINTS = 6


@dataclass(frozen=True, eq=False)
class InextensibleTerm:
    """The inextensible beam's curvature, voltage and inertia terms on the FE model's DOFs (a
    term of :mod:`piezobeam.mhb.models.fem_terms`).

    Attributes
    ----------
    slope, curvature : ndarray, shape (Q, n)
        N' (1) and B (1/m) at the Q Gauss points (for DOFs in m and rad).
    weights : ndarray, shape (Q,)
        Quadrature weights, m.
    EI, m01, rho_A : ndarray, shape (Q,)
        Short-circuit bending stiffness (N m^2), the voltage's moment per volt (N m/V) and the
        mass per length (kg/m) at the points.
    psi : ndarray, shape (Q, n, n)
        Psi(x) at the points, m (for DOFs in m).
    rates, degree, dense, dissipative, stiffness
        2, 3, True (the Jacobians couple every DOF), False, None.
    """

    slope: np.ndarray = field(repr=False)
    curvature: np.ndarray = field(repr=False)
    weights: np.ndarray = field(repr=False)
    EI: np.ndarray = field(repr=False)
    m01: np.ndarray = field(repr=False)
    rho_A: np.ndarray = field(repr=False)
    psi: np.ndarray = field(repr=False)
    rates: int = 2
    degree: int = 3
    dense: bool = True
    dissipative: bool = False
    stiffness: None = None
    _psi_rows: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        # Psi is symmetric in its last two indices: row j of this holds Psi[q, i, j] at (q, i).
        Q, n, _ = self.psi.shape
        rows = np.ascontiguousarray(self.psi.transpose(2, 0, 1)).reshape(n, Q * n)
        object.__setattr__(self, "_psi_rows", frozen(rows))

    def _fields(self, q):
        return q @ self.slope.T, q @ self.curvature.T            # w', w'' at (N, Q)

    def _psi_times(self, x):
        """Psi(x_q) x for samples x (N, n): shape (N, Q, n)."""
        Q, n, _ = self.psi.shape
        return (x @ self._psi_rows).reshape(len(x), Q, n)

    def _inertia_scalar(self, p, v, a):
        """q.Psi.a + v.Psi.v at the points, shape (N, Q) (p = Psi q)."""
        return np.einsum("Nqi,Ni->Nq", p, a) + np.einsum("Nqi,Ni->Nq", self._psi_times(v), v)

    def force(self, q, u, v, a) -> np.ndarray:
        """The curvature, voltage and inertia terms of the module docstring, shape (N, n)."""
        q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
        d1, d2 = self._fields(q)
        ei, m01 = self.weights * self.EI, self.weights * self.m01
        u = np.asarray(u, dtype=float)[:, None]
        along_b = ei * d1 ** 2 * d2 + 0.5 * u * m01 * d1 ** 2
        along_slope = ei * d2 ** 2 * d1 + u * m01 * d2 * d1
        p = self._psi_times(q)
        s = self._inertia_scalar(p, v, a)
        inertia = np.einsum("q,Nq,Nqi->Ni", self.weights * self.rho_A, s, p)
        return along_b @ self.curvature + along_slope @ self.slope + inertia

    def force_voltage(self, q, u, v=None, a=None) -> np.ndarray:
        """d force / d u, shape (N, n)."""
        q = np.asarray(q, dtype=float)
        d1, d2 = self._fields(q)
        m01 = self.weights * self.m01
        return (0.5 * m01 * d1 ** 2) @ self.curvature + (m01 * d2 * d1) @ self.slope

    def jacobians(self, q, u, v, a):
        """(d force / d q, d force / d v, d force / d a), each shape (N, n, n)."""
        q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
        N, n = q.shape
        d1, d2 = self._fields(q)
        ei, m01 = self.weights * self.EI, self.weights * self.m01
        u = np.asarray(u, dtype=float)[:, None]
        b, s1 = self.curvature, self.slope
        cross = 2 * ei * d1 * d2 + u * m01 * d1
        mixed = _weighted_products(cross, b, s1)
        dq = _weighted_products(ei * d1 ** 2, b, b) + _weighted_products(ei * d2 ** 2 + u * m01 * d2, s1, s1) \
            + mixed + mixed.transpose(0, 2, 1)
        p, pa, pv = self._psi_times(q), self._psi_times(a), self._psi_times(v)
        rho = self.weights * self.rho_A
        s = self._inertia_scalar(p, v, a)
        dq += ((rho * s) @ self.psi.reshape(len(rho), -1)).reshape(N, n, n) \
            + np.matmul((rho[:, None] * p).transpose(0, 2, 1), pa)
        weighted = (rho[:, None] * p).transpose(0, 2, 1)
        return dq, 2 * np.matmul(weighted, pv), np.matmul(weighted, p)


def _weighted_products(c, left, right) -> np.ndarray:
    """sum_q c[N, q] left[q, i] right[q, j], shape (N, n, n)."""
    return np.matmul((c[:, :, None] * left[None]).transpose(0, 2, 1), right)


def fe_inextensible_model(system: PiezoBeam, *, point: float, elements: int | None = None) -> FETermModel:
    """The FE model of ``system`` as an inextensible beam (its ``beam.geometry`` is ignored).

    Parameters
    ----------
    system : PiezoBeam
        One end held axially, the other free (checked as for ``geometry = "inextensible"``).
    point : float
        Reporting point x, m.
    elements : int, optional
        Total element count (default: the paper's mesh, :func:`piezobeam.fem.mesh.build_mesh`).

    Returns
    -------
    FETermModel
        The FE steady model with an :class:`InextensibleTerm` (after the non-linear material
        damping's term when the system is lossy).

    Raises
    ------
    ConfigError
        Naming ``beam.geometry`` when no end is free or none holds the beam.
    """
    fe, base, x, weights, sections = linear_fe_at_gauss_points(system, geometry="inextensible", point=point,
                                                              elements=elements, points=GAUSS_POINTS)
    psi = cumulative_products(SimpleNamespace(x=x, weights=weights), lambda s: fe.interpolation(s, 1).T,
                              GAUSS_POINTS, from_right=system.beam.left == "free")
    return compose(base, (InextensibleTerm(
        slope=frozen(fe.interpolation(x, 1)), curvature=frozen(fe.interpolation(x, 2)), weights=frozen(weights),
        EI=frozen(np.array([s.EI for s in sections])),
        m01=frozen(np.array([s.moment_law[0, 1] for s in sections])),
        rho_A=frozen(np.array([s.rho_A for s in sections])),
        psi=frozen(np.ascontiguousarray(psi.transpose(2, 0, 1)))),))
