"""The segmented beam, its members, and the Wittrick-Williams count.

Nodes sit at the segment joints (and at extra cuts inside long segments); each carries
(w, theta).  Continuity of w and w' is built into the nodal unknowns, continuity of
moment EI w'' and shear (EI w'')' into the assembly (equilibrium at the node): the 12
transition and boundary conditions of section 4.1 for any number of segments.  The
global dynamic stiffness K(omega) is assembled from the exact member matrices of
:mod:`.member`, and the number of natural frequencies below omega is (Wittrick &
Williams)

    N(omega) = J0(omega) + s{K(omega)},

J0 the clamped-clamped member eigenvalues below omega, s{K} the negative eigenvalues of
K, counted from the pivots of a block elimination (:mod:`._kernels`).

Members are kept shorter than nu = lambda L = pi at the highest frequency of interest.
Then J0 = 0 and each member matrix is free of poles; without the cut a long member
puts a pole of K (its clamped-clamped frequency, near (n + 1/2) pi) exponentially close
to each natural frequency near (n - 1/2) pi, and the count and determinant would drown in
cancellation.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import ConfigError
from ._kernels import BC_CODES, count_and_determinant, node_states
from .boundary import BoundaryCondition, boundary, rigid_motions

__all__ = ["SegmentedBeam", "Evaluation", "NU_MAX"]

NU_MAX = np.pi
_NU_LIMIT = 4.0  # the kernels need nu below the first clamped-clamped eigenvalue 4.730


@dataclass(frozen=True)
class Evaluation:
    """N(omega), the eigen-determinant D(omega) and the node D was taken at, each shape (n,)."""

    count: np.ndarray
    determinant: np.ndarray
    node: np.ndarray


@dataclass(frozen=True, eq=False)
class SegmentedBeam:
    """A piecewise-uniform Euler-Bernoulli beam and its supports.

    Parameters
    ----------
    x : ndarray, shape (nseg + 1,)
        Joint coordinates, strictly increasing, m.
    EI : ndarray, shape (nseg,)
        Bending stiffness per segment, N m^2.
    rhoA : ndarray, shape (nseg,)
        Mass per unit length per segment, kg/m.
    left, right : BoundaryCondition
    """

    x: np.ndarray
    EI: np.ndarray
    rhoA: np.ndarray
    left: BoundaryCondition
    right: BoundaryCondition

    @classmethod
    def build(cls, x, EI, rhoA, left, right) -> "SegmentedBeam":
        """Validate and freeze the arrays (raises ConfigError)."""
        x = _as_vector(x, "x")
        EI, rhoA = _as_vector(EI, "EI"), _as_vector(rhoA, "rhoA")
        if x.size < 2 or np.any(np.diff(x) <= 0):
            raise ConfigError("x", "joint coordinates must be strictly increasing (at least two)")
        for name, a in (("EI", EI), ("rhoA", rhoA)):
            if a.size != x.size - 1:
                raise ConfigError(name, f"expected {x.size - 1} values (one per segment), got {a.size}")
            if np.any(a <= 0):
                raise ConfigError(name, "must be positive")
        for a in (x, EI, rhoA):
            a.setflags(write=False)
        return cls(x, EI, rhoA, boundary(left, "left"), boundary(right, "right"))

    @property
    def n_members(self) -> int:
        return self.EI.size

    @property
    def span(self) -> float:
        return float(self.x[-1] - self.x[0])

    @cached_property
    def lengths(self) -> np.ndarray:
        return np.diff(self.x)

    @cached_property
    def n_rigid(self) -> int:
        translation, rotation = rigid_motions(self.left, self.right)
        return int(translation) + int(rotation is not None)

    @cached_property
    def _kernel_args(self):
        lref = self.span / self.n_members
        lam = (self.rhoA / self.EI) ** 0.25 * self.lengths
        return (np.ascontiguousarray(lam), self.lengths / lref, self.EI / self.EI.max(),
                BC_CODES[self.left.name], BC_CODES[self.right.name])

    def wavenumbers(self, omega) -> np.ndarray:
        """nu = lambda L of each member, shape (n, nseg) for omega of shape (n,)."""
        omega = np.abs(np.asarray(omega, float)).reshape(-1, 1)
        return np.sqrt(omega) * self._kernel_args[0]

    def refined(self, omega_max: float, nu_max: float = NU_MAX) -> "SegmentedBeam":
        """The same beam with each segment cut into equal members of nu <= nu_max at omega_max.

        At least two members, so that an interior node exists.
        """
        nu = self.wavenumbers([omega_max])[0]
        pieces = np.maximum(1, np.ceil(nu / nu_max).astype(int))
        if pieces.sum() < 2:
            pieces[0] = 2
        if np.all(pieces == 1):
            return self
        x = np.concatenate([np.linspace(x0, x1, k + 1)[:-1] for x0, x1, k in
                            zip(self.x[:-1], self.x[1:], pieces)] + [self.x[-1:]])
        return SegmentedBeam.build(x, np.repeat(self.EI, pieces), np.repeat(self.rhoA, pieces),
                                   self.left, self.right)

    def evaluate(self, omega, nodes=None) -> Evaluation:
        """N(omega) and D(omega) for omega > 0 (members must be short: see :meth:`refined`).

        Parameters
        ----------
        omega : ndarray, shape (n,), rad/s
        nodes : ndarray of int, shape (n,), optional
            Interior node at which D is taken (default: the best-conditioned one).
        """
        omega = np.ascontiguousarray(omega, dtype=float).ravel()
        n = omega.size
        if n and np.sqrt(omega.max()) * self._kernel_args[0].max() > _NU_LIMIT:
            raise ValueError("members too long for this frequency; use refined()")
        nodes = np.full(n, -1, np.int64) if nodes is None else np.ascontiguousarray(nodes, np.int64)
        counts, dets, used = np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64)
        count_and_determinant(omega, *self._kernel_args, nodes, counts, dets, used)
        return Evaluation(counts, dets, used)  # + J0, which is 0 for members with nu < 4.73

    def count_below(self, omega) -> np.ndarray:
        """Natural frequencies (rigid modes included) strictly below omega, shape of omega."""
        omega = np.asarray(omega, float)
        flat = omega.ravel()
        out = np.zeros(flat.shape, dtype=np.int64)
        pos = flat > 0
        if np.any(pos):
            beam = self.refined(float(flat[pos].max()))
            out[pos] = beam.evaluate(flat[pos]).count
        return out.reshape(omega.shape)

    def nodal_vectors(self, omega) -> np.ndarray:
        """Unit nodal vectors (w_j, theta_j * L_ref) of the eigenfunctions, shape (k, nseg + 1, 2)."""
        return np.array([node_states(float(w), *self._kernel_args) for w in np.atleast_1d(omega)])

    def member_ends(self, nodal) -> np.ndarray:
        """Member end data (w0, w_xi(0), w1, w_xi(1)) from nodal vectors (k, nseg + 1, 2).

        Returns
        -------
        ndarray, shape (k, nseg, 4)
        """
        w, theta = nodal[..., 0], nodal[..., 1]
        ell = self._kernel_args[1]
        return np.stack([w[:, :-1], theta[:, :-1] * ell, w[:, 1:], theta[:, 1:] * ell], axis=-1)


def _as_vector(a, name: str) -> np.ndarray:
    try:
        out = np.array(a, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ConfigError(name, "expected an array of numbers") from None
    if not np.all(np.isfinite(out)):
        raise ConfigError(name, "values must be finite")
    return out
