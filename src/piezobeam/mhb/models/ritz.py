"""The n-mode Ritz model, eq. (25), as a steady-state model of the balance.

    M p'' + D p' + K p + K2[p, p] + K3[p, p, p] = U(t) (F + G1 p + G2[p, p])

is ``M p'' + D p' + K p + force(p, U) = 0`` with

    force(p, U) = K2[p, p] + K3[p, p, p] - U (F + G1 p + G2[p, p]).

Every tensor is applied as one matrix product with the Kronecker powers p (x) p and
p (x) p (x) p of all samples at once, and so is the exact Jacobian

    d force_k / d p_l = (K2[k,l,j] + K2[k,j,l]) p_j
                        + (K3[k,l,j,m] + K3[k,j,l,m] + K3[k,j,m,l]) p_j p_m
                        - U (G1[k,l] + (G2[k,l,j] + G2[k,j,l]) p_j),

which holds whether or not the tensors are symmetric.

With the longitudinal inertia of the inextensible beam (``rom.inertia`` = N, piezobeam.geometry)
the force also holds N[k, i, j, l] q_i (q_j a_l + v_j v_l) of the velocity v and acceleration a,
and the model declares ``rates = 2`` (the engine's protocol for rate-dependent forces).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ...rom.extended import extend_ritz
from ._arrays import dense_pattern, frozen

if TYPE_CHECKING:
    from ...rom.model import ReducedModel

__all__ = ["RitzModel", "ritz_model"]




def _samples(q, u):
    """q as an (N, n) array and u as (N, 1), real (or complex, for complex-step derivatives)."""
    q = np.asarray(q)
    u = np.asarray(u)
    if not (np.iscomplexobj(q) or np.iscomplexobj(u)):
        q, u = q.astype(float, copy=False), u.astype(float, copy=False)
    return q, u[:, None]


def _require_rates(v, a, what: str) -> None:
    if v is None or a is None:
        from ...errors import PiezobeamError
        raise PiezobeamError(f"{what}: this Ritz model has longitudinal inertia (geometry = \"inextensible\"), "
                             "a force that depends on velocity and acceleration; the solver must pass v and a "
                             "(rates = 2 of the engine protocol)")


def _kron_powers(q: np.ndarray):
    """q (x) q, shape (N, n^2), and q (x) q (x) q, shape (N, n^3), row-major."""
    N, n = q.shape
    qq = (q[:, :, None] * q[:, None, :]).reshape(N, n * n)
    qqq = (qq[:, :, None] * q[:, None, :]).reshape(N, n * n * n)
    return qq, qqq


@dataclass(frozen=True, eq=False)
class RitzModel:
    """The Ritz model of eq. (25) in the form the multi-harmonic balance consumes.

    Build it with :func:`ritz_model`.  Coordinates q are the Ritz amplitudes p (units of
    the shape functions' amplitude); the voltage u is in V.

    Attributes
    ----------
    n : int
        Number of shape functions.
    degree : int
        Highest total degree of :meth:`force` in (q, u): 3 with K3 or G2, else 2 with K2
        or G1, else 1.
    mass, damping, stiffness : ndarray, shape (n, n)
        M, D, K of eq. (25) (K is the short-circuit stiffness, u = 0).
    output : ndarray, shape (n,)
        Phi_k(point): the deflection at the reporting point is ``output @ q`` (m).
    pattern : tuple of ndarray, shape (n^2,) each
        (rows, cols) of every entry of the dense n x n Jacobian, row-major.
    point : float
        The reporting point, m.
    rom : piezobeam.rom.ReducedModel
        The tensors the model was built from.
    """

    n: int
    degree: int
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    output: np.ndarray
    pattern: tuple
    point: float
    rom: ReducedModel = field(repr=False)
    _k2: np.ndarray = field(repr=False)
    _k3: np.ndarray = field(repr=False)
    _g2: np.ndarray = field(repr=False)
    _dk2: np.ndarray = field(repr=False)
    _dk3: np.ndarray = field(repr=False)
    _dg2: np.ndarray = field(repr=False)
    rates: int = 0
    _inertia: np.ndarray | None = field(default=None, repr=False)

    def force(self, q, u, v=None, a=None) -> np.ndarray:
        """K2[q, q] + K3[q, q, q] - u (F + G1 q + G2[q, q]) for every sample.

        Parameters
        ----------
        q : array_like, shape (N, n)
            Coordinates at N time samples.
        u : array_like, shape (N,)
            Instantaneous voltage, V.

        Returns
        -------
        ndarray, shape (N, n)
            N (generalised).  Complex q or u give a complex result (the polynomial
            evaluated as written), which makes complex-step derivatives exact.
        """
        q, u = _samples(q, u)
        qq, qqq = _kron_powers(q)
        rom = self.rom
        elastic = qq @ self._k2.T + qqq @ self._k3.T
        out = elastic - u * (rom.forcing + q @ rom.parametric_linear.T + qq @ self._g2.T)
        if self._inertia is not None:
            _require_rates(v, a, "force")
            out = out + rom.inertia_force(q, v, a)
        return out

    def force_jacobian(self, q, u, v=None, a=None) -> np.ndarray:
        """d force[rows] / d q[cols] on :attr:`pattern`, shape (N, n^2)."""
        q, u = _samples(q, u)
        qq, _ = _kron_powers(q)
        elastic = q @ self._dk2.T + qq @ self._dk3.T
        out = elastic - u * (self.rom.parametric_linear.reshape(1, -1) + q @ self._dg2.T)
        if self._inertia is not None:
            _require_rates(v, a, "force_jacobian")
            n, N = self.n, self._inertia
            dq = np.einsum("kcjl,Nj,Nl->Nkc", N, q, a) + np.einsum("kicl,Ni,Nl->Nkc", N, q, a) \
                + np.einsum("kcjl,Nj,Nl->Nkc", N, v, v)
            out = out + dq.reshape(-1, n * n)
        return out

    def force_rate_jacobian(self, q, u, v, a):
        """(d force / d v, d force / d a) on :attr:`pattern`, each shape (N, n^2) (zero without inertia terms)."""
        q = np.asarray(q)
        if self._inertia is None:
            zero = np.zeros((q.shape[0], self.n * self.n))
            return zero, zero
        N = self._inertia
        dv = np.einsum("kicl,Ni,Nl->Nkc", N, q, v) + np.einsum("kijc,Ni,Nj->Nkc", N, q, v)
        da = np.einsum("kijc,Ni,Nj->Nkc", N, q, q)
        return dv.reshape(q.shape[0], -1), da.reshape(q.shape[0], -1)

    def peak_strain(self, q) -> np.ndarray:
        """Largest |S| in the piezoceramic for coordinates q, shape q.shape[:-1] (NaN without ceramic)."""
        return self.rom.peak_strain(q)


def ritz_model(rom, *, point: float) -> RitzModel:
    """The n-mode Ritz model ``rom`` as a steady-state model (dense Jacobian pattern).

    Parameters
    ----------
    rom : piezobeam.rom.ReducedModel
        Tensors of eq. (25) (:func:`piezobeam.rom.reduced_model`).
    point : float
        Reporting point x, m: ``output`` is Phi(x), so that ``output @ q`` is w(x).

    Returns
    -------
    RitzModel

    Raises
    ------
    PiezobeamError
        For a point off the beam (raised by the shape functions).

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> from piezobeam.rom import reduced_model
    >>> model = ritz_model(reduced_model(default_system(), modes=(0,)), point=0.37)
    >>> model.n, model.degree, model.force(np.zeros((1, 1)), np.ones(1)).shape
    (1, 3, (1, 1))
    """
    n = rom.n
    output = np.asarray(rom.shape_values(np.array([float(point)])), dtype=float)[:, 0]
    k2, k3, g2 = rom.quadratic, rom.cubic, rom.parametric_quadratic
    dk2 = k2 + k2.transpose(0, 2, 1)                                 # [k, l, j]
    dk3 = k3 + k3.transpose(0, 2, 1, 3) + k3.transpose(0, 3, 1, 2)   # [k, l, j, m]
    dg2 = g2 + g2.transpose(0, 2, 1)
    inertia = getattr(rom, "inertia", None)
    cubic = np.any(k3 != 0) or np.any(g2 != 0) or inertia is not None
    quadratic = np.any(k2 != 0) or np.any(rom.parametric_linear != 0)
    # electrostriction and non-linear damping, when the ReducedModel has them
    return extend_ritz(RitzModel(
        n=n,
        degree=3 if cubic else 2 if quadratic else 1,
        mass=frozen(rom.mass),
        damping=frozen(rom.damping),
        stiffness=frozen(rom.stiffness),
        output=frozen(output),
        pattern=dense_pattern(n),
        point=float(point),
        rom=rom,
        _k2=frozen(k2.reshape(n, n * n)),
        _k3=frozen(k3.reshape(n, n ** 3)),
        _g2=frozen(g2.reshape(n, n * n)),
        _dk2=frozen(dk2.reshape(n * n, n)),
        _dk3=frozen(dk3.reshape(n * n, n * n)),
        _dg2=frozen(dg2.reshape(n * n, n)),
        rates=0 if inertia is None else 2,
        _inertia=None if inertia is None else frozen(inertia),
    ))
