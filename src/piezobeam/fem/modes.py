"""Natural frequencies and mode shapes of the finite-element model (short circuit, U = 0).

K phi = omega^2 M phi with the sparse matrices of :class:`~piezobeam.fem.model.FEModel`:
shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) for large models, dense ``eigh``
for small ones.  The eigenvalues are then the Rayleigh quotients of the mode vectors with
the strain energy summed element by element, which keeps them accurate on fine meshes.  The shift lies below zero, so rigid-body modes (free-free beams with
``allow_rigid_modes``) are found as zero frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse.linalg as sla

from ..errors import PiezobeamError
from ..system import PiezoBeam
from .model import FEModel

__all__ = ["FEModes", "fe_modes", "rigid_mode_count", "DENSE_LIMIT"]

DENSE_LIMIT = 200  # models with at most this many DOFs use dense eigh


@dataclass(frozen=True, eq=False)
class FEModes:
    """Modes of the FE model.

    Attributes
    ----------
    frequencies_hz : ndarray, shape (k,)
        Natural frequencies, Hz, ascending.
    omega : ndarray, shape (k,)
        Circular natural frequencies, rad/s.
    vectors : ndarray, shape (n, k)
        Mass-normalised mode vectors on the free DOFs (phi^T M phi = 1); each is signed so
        that its largest deflection is positive.
    model : FEModel
    success : bool
    message : str
    """

    frequencies_hz: np.ndarray
    omega: np.ndarray
    vectors: np.ndarray
    model: FEModel = field(repr=False)
    success: bool = True
    message: str = ""

    @property
    def elements(self) -> int:
        return self.model.mesh.n_elements

    def shapes(self, x, derivative: int = 0) -> np.ndarray:
        """Mode shapes (or their derivative) at points ``x`` (m), shape (k, len(x)).

        Evaluated with the Hermite interpolation of each element; units m^-k kg^-1/2.
        """
        return (self.model.interpolation(x, derivative) @ self.vectors).T

    def plot(self, ax=None, points: int = 401):
        """Draw the mode shapes; returns the matplotlib Axes."""
        from .plots import plot_modes

        return plot_modes(self, ax=ax, points=points)


def fe_modes(system_or_model: PiezoBeam | FEModel, count: int = 5, elements: int | None = None,
             size: float | None = None) -> FEModes:
    """The ``count`` lowest modes of the FE model.

    Parameters
    ----------
    system_or_model : PiezoBeam or FEModel
        A system is meshed with ``elements``/``size`` (the paper's mesh by default).
    count : int
        Number of modes (at most the number of free DOFs).

    Returns
    -------
    FEModes

    Raises
    ------
    PiezobeamError
        ``count`` below 1 or above the number of DOFs; mesh errors.

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> float(round(fe_modes(default_system(), count=1).frequencies_hz[0], 3))
    15.577
    """
    model = _as_model(system_or_model, elements, size)
    if isinstance(count, bool) or int(count) != count or count < 1:
        raise PiezobeamError(f"number of modes must be a positive integer, got {count!r}")
    if count > model.n:
        raise PiezobeamError(f"{count} modes requested but the model has only {model.n} DOFs; "
                             "use more elements")
    try:
        lam, vec = _solve(model, int(count))
    except (sla.ArpackNoConvergence, la.LinAlgError) as err:
        empty = np.full(count, np.nan)
        return FEModes(empty, empty, np.full((model.n, count), np.nan), model, False,
                       f"eigenvalue solver failed: {err}")
    vec = _normalise(model, vec)
    lam = _strain_energy(model, vec)  # Rayleigh quotients, as phi^T M phi = 1
    rigid = rigid_mode_count(model.system)
    lam[:rigid] = 0.0
    omega = np.sqrt(np.clip(lam, 0.0, None))
    message = f"{count} modes of {model.mesh.n_elements} elements"
    if rigid:
        message += f"; the first {min(rigid, count)} are rigid-body modes"
    return FEModes(omega / (2 * np.pi), omega, vec, model, True, message)


def rigid_mode_count(system: PiezoBeam) -> int:
    """Independent rigid motions w = a + b x the supports allow (0, 1 or 2)."""
    beam = system.beam
    rows = []
    for bc, x in ((beam.left, 0.0), (beam.right, beam.length)):
        if bc in ("clamped", "pinned"):
            rows.append([1.0, x])
        if bc in ("clamped", "sliding"):
            rows.append([0.0, 1.0])
    return 2 - (np.linalg.matrix_rank(np.array(rows)) if rows else 0)


def _as_model(system_or_model, elements, size) -> FEModel:
    if isinstance(system_or_model, FEModel):
        return system_or_model
    return FEModel.from_system(system_or_model, elements=elements, size=size)


def _solve(model: FEModel, count: int):
    K, M = model.stiffness, model.mass
    if model.n <= DENSE_LIMIT or count >= model.n - 1:
        lam, vec = la.eigh(K.toarray(), M.toarray(), subset_by_index=[0, count - 1])
        return lam, vec
    sigma = -_eigenvalue_scale(model)
    lam, vec = sla.eigsh(K.tocsc(), k=count, M=M.tocsc(), sigma=sigma, which="LM")
    order = np.argsort(lam)
    return lam[order], vec[:, order]


def _eigenvalue_scale(model: FEModel) -> float:
    """EI / (rho_A l^4): a lower scale of the first non-rigid eigenvalue omega^2."""
    return float(model.EI.min() / (model.rho_A.max() * model.mesh.length ** 4))


def _strain_energy(model: FEModel, vec: np.ndarray) -> np.ndarray:
    """phi^T K phi summed element by element as int EI kappa^2 dx, shape (k,).

    A sum of positive terms: unlike the product with the assembled K, whose rows cancel
    to O(eps (l / h)^4), it keeps the eigenvalues accurate to round-off on fine meshes.
    """
    _, W = model._quadrature
    kappa = model.curvature(vec.T)
    return np.einsum("eg,e,keg->k", W, model.EI, kappa**2)


def _normalise(model: FEModel, vec: np.ndarray) -> np.ndarray:
    mass = np.einsum("ik,ik->k", vec, model.mass @ vec)
    vec = vec / np.sqrt(mass)
    w = vec[model.mesh.free_dofs % 2 == 0]
    sign = np.sign(w[np.argmax(np.abs(w), axis=0), np.arange(vec.shape[1])])
    return vec * np.where(sign == 0, 1.0, sign)
