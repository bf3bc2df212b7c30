"""Scatter of element vectors and matrices into the free DOFs of a beam mesh.

Element DOFs (w1, w1', w2, w2') of element e are the global DOFs 2e .. 2e + 3; the
boundary conditions remove some end DOFs.  The free DOFs keep their order, so every
assembled matrix is banded with half-bandwidth 3.  Besides scipy.sparse matrices this
module writes that band directly in LAPACK's general band storage, which the time
integrator factorises with ``dgbtrf``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack

from ..errors import SolverError

__all__ = ["Assembler", "BandedLU", "HALF_BAND"]

HALF_BAND = 3


class Assembler:
    """Gather and scatter between free DOFs and element DOFs.

    Parameters
    ----------
    element_dofs : ndarray of int, shape (n_elements, 4)
        Global DOFs of each element.
    free : ndarray of int, shape (n,)
        Global numbers of the free DOFs, ascending.
    n_dofs : int
        Number of global DOFs.
    """

    def __init__(self, element_dofs: np.ndarray, free: np.ndarray, n_dofs: int):
        reduced = np.full(n_dofs, -1)
        reduced[free] = np.arange(len(free))
        local = reduced[element_dofs]
        self.n = len(free)
        self.n_elements = element_dofs.shape[0]
        flat = local.ravel()
        self._index = np.where(local >= 0, local, self.n)  # constrained DOFs -> a zero slot
        self._flat_index = self._index.ravel()
        cols = np.flatnonzero(flat >= 0)
        # P maps element DOF vectors (flattened) onto the free DOFs: f = P @ f_e.
        self._P = sp.csr_matrix((np.ones(len(cols)), (flat[cols], cols)), shape=(self.n, flat.size))
        self._PT = self._P.T.tocsr()
        rows = np.broadcast_to(local[:, :, None], (self.n_elements, 4, 4)).ravel()
        colsm = np.broadcast_to(local[:, None, :], (self.n_elements, 4, 4)).ravel()
        keep = (rows >= 0) & (colsm >= 0)
        self._entries = np.flatnonzero(keep)
        self._rows, self._cols = rows[keep], colsm[keep]
        kl = ku = HALF_BAND
        self._band_rows = 2 * kl + ku + 1
        self._band_index = (kl + ku + self._rows - self._cols) * self.n + self._cols

    def gather(self, q: np.ndarray) -> np.ndarray:
        """Element DOF values, shape (..., n_elements, 4), from free-DOF values (..., n)."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            return np.append(q, 0.0)[self._index]
        else:
            qe = (q.reshape(-1, self.n) @ self._P).reshape(q.shape[:-1] + (-1,))
        return qe.reshape(q.shape[:-1] + (self.n_elements, 4))

    def vector(self, fe: np.ndarray) -> np.ndarray:
        """Assemble element vectors, shape (..., n_elements, 4), into (..., n)."""
        lead = fe.shape[:-2]
        if not lead:
            return np.bincount(self._flat_index, fe.ravel(), self.n + 1)[: self.n]
        flat = fe.reshape(-1, self.n_elements * 4)
        return (flat @ self._PT).reshape(lead + (self.n,))

    def sparse(self, ke: np.ndarray) -> sp.csr_matrix:
        """Assemble element matrices, shape (n_elements, 4, 4), into a CSR matrix (n, n)."""
        data = ke.ravel()[self._entries]
        return sp.csr_matrix((data, (self._rows, self._cols)), shape=(self.n, self.n))

    def band(self, ke: np.ndarray) -> np.ndarray:
        """Assemble element matrices into LAPACK general band storage, shape (10, n).

        Row ``kl + ku + i - j`` of column j holds A[i, j] (kl = ku = 3); the first kl rows
        are workspace for the factorisation.
        """
        data = ke.ravel()[self._entries]
        out = np.bincount(self._band_index, weights=data, minlength=self._band_rows * self.n)
        return out.reshape(self._band_rows, self.n)


class BandedLU:
    """LU factors of a banded matrix in the storage of :meth:`Assembler.band`.

    Examples
    --------
    >>> lu = BandedLU(band)            # doctest: +SKIP
    >>> x = lu.solve(b)                # doctest: +SKIP
    """

    def __init__(self, band: np.ndarray):
        self._lu, self._piv, info = lapack.dgbtrf(band, HALF_BAND, HALF_BAND)
        if info != 0:
            raise SolverError("the effective stiffness matrix is singular")

    def solve(self, b: np.ndarray) -> np.ndarray:
        x, info = lapack.dgbtrs(self._lu, HALF_BAND, HALF_BAND, b, self._piv)
        if info != 0:
            raise SolverError("banded solve failed")
        return x
