"""The finite-element model (section 6) as a sparse steady-state model of the balance.

:class:`piezobeam.fem.FEModel` gives ``M q'' + D q' + f_int(q, U) = 0`` with
f_int = int B^T M(kappa, U) dx and the section law M = sum_nj m_nj kappa^n U^j (the
electrical load is its U term).  Split off the linear short-circuit stiffness
K = int B^T m_10 B dx:

    force(q, U) = f_int(q, U) - K q,      d force / d q = K_T(q, U) - K.

kappa = B q is linear in q, so force is a polynomial in (q, U) of total degree
max{n + j : m_nj != 0} over the elements (3 for Table 2: E_c^(2) kappa^3 and
gamma_2 kappa^2 U), and its Jacobian has the banded pattern of the assembled element
matrices (half-bandwidth 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from ._arrays import frozen
from .fem_damping import damped_fem_model

if TYPE_CHECKING:
    from ...fem.model import FEModel

__all__ = ["FEMSteadyModel", "fem_model"]



def _element_scatter(mesh, n: int):
    """The Jacobian pattern and the map from element matrix entries onto it.

    Returns (rows, cols) of the unique non-zeros of an assembled n x n matrix, the
    flat indices of the element entries (e, i, j) that land on a free row and column,
    and the sparse matrix S, shape (len(entries), nnz), with assembled values = flat @ S.
    """
    reduced = np.full(mesh.n_dofs, -1)
    reduced[mesh.free_dofs] = np.arange(n)
    local = reduced[mesh.element_dofs]                       # (ne, 4)
    ne = local.shape[0]
    rows = np.broadcast_to(local[:, :, None], (ne, 4, 4)).ravel()
    cols = np.broadcast_to(local[:, None, :], (ne, 4, 4)).ravel()
    entries = np.flatnonzero((rows >= 0) & (cols >= 0))
    keys, slot = np.unique(rows[entries] * n + cols[entries], return_inverse=True)
    scatter = sp.csr_matrix((np.ones(len(entries)), (np.arange(len(entries)), slot)),
                            shape=(len(entries), len(keys)))
    return (keys // n, keys % n), entries, scatter


@dataclass(frozen=True, eq=False)
class FEMSteadyModel:
    """The meshed piezo-beam in the form the multi-harmonic balance consumes.

    Build it with :func:`fem_model`.  Coordinates q are the free (w, w') DOFs in node
    order (m, rad); the voltage u is in V.

    Attributes
    ----------
    n : int
        Number of free DOFs.
    degree : int
        Highest total degree of :meth:`force` in (q, u): max{n + j : m_nj != 0}.
    mass, damping, stiffness : scipy.sparse.csr_matrix, shape (n, n)
        M, D = alpha M + beta K (eq. 28) and the short-circuit stiffness K (u = 0).
    output : ndarray, shape (n,)
        Hermite interpolation row: the deflection at the reporting point is ``output @ q``.
    pattern : tuple of ndarray, shape (nnz,) each
        (rows, cols) of the non-zeros of K_T, row-major.
    point : float
        The reporting point, m.
    fe_model : piezobeam.fem.FEModel
    """

    n: int
    degree: int
    mass: sp.csr_matrix
    damping: sp.csr_matrix
    stiffness: sp.csr_matrix
    output: np.ndarray
    pattern: tuple
    point: float
    fe_model: FEModel = field(repr=False)
    _entries: np.ndarray = field(repr=False)
    _scatter: sp.csr_matrix = field(repr=False)
    _linear_entries: np.ndarray = field(repr=False)

    def force(self, q, u) -> np.ndarray:
        """f_int(q, u) - K q for every sample.

        Parameters
        ----------
        q : array_like, shape (N, n)
            DOFs at N time samples, m and rad.
        u : array_like, shape (N,)
            Instantaneous voltage, V.

        Returns
        -------
        ndarray, shape (N, n)
            N (and N m on the slope DOFs).
        """
        q = np.asarray(q, dtype=float)
        u = np.asarray(u, dtype=float)
        return self.fe_model.internal_force(q, u) - (self.stiffness @ q.T).T

    def force_jacobian(self, q, u) -> np.ndarray:
        """K_T(q, u) - K on :attr:`pattern`, shape (N, nnz)."""
        q = np.asarray(q, dtype=float)
        u = np.asarray(u, dtype=float)
        ke = self.fe_model.element_tangents(q, u).reshape(len(q), -1)[:, self._entries]
        return (ke - self._linear_entries) @ self._scatter

    def force_voltage(self, q, u, v=None, a=None) -> np.ndarray:
        """d force / d u, shape (N, n): a central difference, exact because the section law is at
        most quadratic in U (electrostriction, docs/electrostriction.md)."""
        q = np.asarray(q, dtype=float)
        u = np.asarray(u, dtype=float)
        return 0.5 * (self.fe_model.internal_force(q, u + 1.0) - self.fe_model.internal_force(q, u - 1.0))

    def peak_strain(self, q) -> np.ndarray:
        """Largest |S| in the piezoceramic, shape q.shape[:-1]."""
        return self.fe_model.peak_strain(q)


def _degree(moment_law: np.ndarray) -> int:
    e, n, j = np.nonzero(moment_law)
    return int(np.max(n + j)) if n.size else 1


def fem_model(fe_model, *, point: float) -> FEMSteadyModel:
    """The finite-element model ``fe_model`` as a sparse steady-state model.

    Parameters
    ----------
    fe_model : piezobeam.fem.FEModel
        The meshed beam (:meth:`piezobeam.fem.FEModel.from_system`).
    point : float
        Reporting point x, m: ``output @ q`` is w(x) from the Hermite interpolation.

    Returns
    -------
    FEMSteadyModel or FETermModel
        The latter (:func:`.fem_terms.compose` with :class:`.fem_damping.MaterialDampingTerm`,
        rates = 1) when a section has non-linear material damping (``strain_damping_2`` or
        ``rate_damping_3`` non-zero).

    Raises
    ------
    PiezobeamError
        For a point off the beam.

    Examples
    --------
    >>> from piezobeam.fem import FEModel
    >>> from piezobeam.system import default_system
    >>> model = fem_model(FEModel.from_system(default_system()), point=0.37)
    >>> model.n, model.degree, len(model.pattern[0])
    (26, 3, 148)
    """
    x = fe_model.system.check_point(float(point))
    n = fe_model.n
    pattern, entries, scatter = _element_scatter(fe_model.mesh, n)
    linear = fe_model.element_tangents(np.zeros(n), 0.0).reshape(-1)[entries]
    return damped_fem_model(FEMSteadyModel(
        n=n,
        degree=_degree(fe_model.moment_law),
        mass=fe_model.mass,
        damping=fe_model.damping,
        stiffness=fe_model.stiffness,
        output=frozen(fe_model.interpolation([x])[0]),
        pattern=(frozen(pattern[0], int), frozen(pattern[1], int)),
        point=float(x),
        fe_model=fe_model,
        _entries=entries,
        _scatter=scatter,
        _linear_entries=frozen(linear),
    ))
