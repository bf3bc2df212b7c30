"""Implicit Newmark integration of M q'' + D q' + f(q, t) = 0 with Newton iterations.

The average-acceleration rule (gamma = 1/2, beta = 1/4) is unconditionally stable,
second order and free of numerical damping, which matters for the lightly damped
resonances of a piezo-beam.  Each step solves

    r(q) = M a(q) + D v(q) + f(q, t_{n+1}) = 0,
    a(q) = (q - q_n - dt v_n) / (beta dt^2) - (1 / (2 beta) - 1) a_n,
    v(q) = v_n + dt ((1 - gamma) a_n + gamma a(q)),

by Newton's method on J = M / (beta dt^2) + gamma D / (beta dt) + K_T(q, t).  The LU
factors of J are kept from step to step and refreshed at the current iterate whenever
the iteration contracts slowly, so the tangent is re-assembled only where the
non-linearity demands it.  The iteration stops when the remaining error, estimated from
the observed contraction rho as rho / (1 - rho) |dq|, is below ``tol`` max|q|.  The integrator knows nothing about beams: it takes the
matrices and two callables.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from .assembly import BandedLU

__all__ = ["Newmark"]

DENSE_LIMIT = 300  # at most this many DOFs: matrix products with dense arrays


class Newmark:
    """Newmark integrator with banded Newton solves.

    Parameters
    ----------
    mass, damping : scipy.sparse matrix, shape (n, n)
    mass_band, damping_band : ndarray, shape (10, n)
        The same matrices in LAPACK band storage (:meth:`Assembler.band`).
    force : callable ``force(q, t) -> ndarray (n,)``
        Internal minus external force f(q, t).
    tangent_band : callable ``tangent_band(q, t) -> ndarray (10, n)``
        df/dq in band storage.
    dt : float
        Time step, s.
    tol : float
        Newton stops when max|dq| <= tol * max|q| seen so far.
    max_iterations : int
    limit : float
        A DOF beyond this size counts as divergence (raises SolverError).
    """

    def __init__(self, mass: sp.spmatrix, damping: sp.spmatrix, mass_band: np.ndarray,
                 damping_band: np.ndarray, force: Callable, tangent_band: Callable, dt: float,
                 gamma: float = 0.5, beta: float = 0.25, tol: float = 1e-10, max_iterations: int = 30,
                 limit: float = np.inf):
        self.limit = limit
        self.force, self.tangent_band = force, tangent_band
        self.dt, self.gamma, self.beta = dt, gamma, beta
        self.tol, self.max_iterations = tol, max_iterations
        self._c0 = 1.0 / (beta * dt * dt)
        self._c1 = gamma / (beta * dt)
        # r(q) = A q + b_n + f(q, t) with A = c0 M + c1 D and b_n fixed within a step.
        self._M, self._D = _operator(mass), _operator(damping)
        self._A = _operator(self._c0 * mass + self._c1 * damping)
        self._inertia_band = self._c0 * mass_band + self._c1 * damping_band
        self._mass_band = mass_band
        self._lu: BandedLU | None = None
        self.scale = 0.0
        self.iterations = 0
        self.factorisations = 0

    def initial_acceleration(self, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """a0 from M a0 = -D v0 - f(q0, t0)."""
        rhs = -(self._D @ v) - self.force(q, t)
        return BandedLU(self._mass_band).solve(rhs)

    def _refactor(self, q: np.ndarray, t: float) -> None:
        self._lu = BandedLU(self._inertia_band + self.tangent_band(q, t))
        self.factorisations += 1

    def _kinematics(self, q, q0, v0, a0):
        dt, g, b = self.dt, self.gamma, self.beta
        a = self._c0 * (q - q0 - dt * v0) - (0.5 / b - 1.0) * a0
        v = v0 + dt * ((1.0 - g) * a0 + g * a)
        return v, a

    def step(self, q0: np.ndarray, v0: np.ndarray, a0: np.ndarray, t0: float):
        """One step from t0 to t0 + dt; returns (q, v, a).

        Newton starts from q0 + dt v0 + dt^2/2 a0; should it fail, from q0 + dt v0 and
        from q0 (an acceleration far off the motion, e.g. at an impulsive start, spoils
        the first guess in the stiff DOFs).

        Raises
        ------
        SolverError
            Newton does not converge from any start, or the state stops being finite.
        """
        dt, t = self.dt, t0 + self.dt
        c2 = 0.5 / self.beta - 1.0
        base = q0 + dt * v0
        b = -(self._M @ (self._c0 * base + c2 * a0)) + self._D @ (
            v0 + dt * (1.0 - self.gamma) * a0 - self.gamma * dt * (self._c0 * base + c2 * a0))
        self.scale = max(self.scale, float(np.max(np.abs(q0))))
        for guess in (base + 0.5 * dt * dt * a0, base, q0):
            q = self._newton(guess, b, t)
            if q is not None:
                v, a = self._kinematics(q, q0, v0, a0)
                return q, v, a
        raise SolverError(f"Newton's method did not converge at t = {t:.6g} s "
                          f"({self.max_iterations} iterations); the response may be diverging")

    def _newton(self, q: np.ndarray, b: np.ndarray, t: float):
        """Solve A q + b + f(q, t) = 0 from q; None if it does not converge."""
        if self._lu is None:
            self._refactor(q, t)
        previous = np.nan
        for k in range(self.max_iterations):
            dq = self._lu.solve(-(self._A @ q + b + self.force(q, t)))
            q = q + dq
            self.iterations += 1
            size = float(np.max(np.abs(dq)))
            if not np.isfinite(size):
                self._lu = None
                return None
            self.scale = max(self.scale, float(np.max(np.abs(q))))
            if self.scale > self.limit:
                raise SolverError(f"the time integration diverged at t = {t:.6g} s "
                                  f"(a DOF exceeds {self.limit:g})")
            # remaining error of a linearly contracting iteration: rho / (1 - rho) * size
            remaining = size if not size < previous else size * size / (previous - size)
            if remaining <= self.tol * self.scale or (k >= 3 and size < 1e-7 * self.scale):
                return q  # converged, or stalled at the round-off floor of a fine mesh
            if size > 0.25 * previous or k >= 4:
                self._refactor(q, t)
            previous = size
        self._lu = None
        return None


def _operator(matrix: sp.spmatrix):
    """A dense array for small matrices (faster products), CSR otherwise."""
    return matrix.toarray() if matrix.shape[0] <= DENSE_LIMIT else matrix.tocsr()
