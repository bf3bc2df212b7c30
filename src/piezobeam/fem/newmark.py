"""Implicit Newmark integration of M q'' + D q' + f(q, q', t) = 0 with Newton iterations.

The average-acceleration rule (gamma = 1/2, beta = 1/4) is unconditionally stable,
second order and free of numerical damping, which matters for the lightly damped
resonances of a piezo-beam.  Each step solves

    r(q) = M a(q) + D v(q) + f(q, v(q), t_{n+1}) = 0,
    a(q) = (q - q_n - dt v_n) / (beta dt^2) - (1 / (2 beta) - 1) a_n,
    v(q) = v_n + dt ((1 - gamma) a_n + gamma a(q)),

by Newton's method on its exact tangent (dv/dq = gamma / (beta dt), da/dq = 1 / (beta dt^2))

    J = M / (beta dt^2) + gamma (D + C_T(q, v)) / (beta dt) + K_T(q, v, t),

K_T = df/dq and C_T = df/dv (zero unless the force depends on the velocity, as the
non-linear material damping does).  The LU
factors of J are kept from step to step and refreshed at the current iterate whenever
the iteration contracts slowly, so the tangent is re-assembled only where the
non-linearity demands it.  The iteration stops when the remaining error, estimated from
the observed contraction rho as rho / (1 - rho) |dq|, is below ``tol`` max|q|.  The integrator
knows nothing about beams: it takes the matrices and two callables.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from .._frequency import keyword_arguments
from ..errors import SolverError
from .assembly import BandedLU

__all__ = ["Newmark", "warped_frequency"]

DENSE_LIMIT = 300  # at most this many DOFs: matrix products with dense arrays


@keyword_arguments(positional=0)
def warped_frequency(*, omega, steps_per_period):
    """The frequency at which the continuous system responds as Newmark does at ``omega``.

    Average acceleration is the trapezoidal rule on the first-order form, which maps
    s = i Omega to (2/dt) (z - 1)/(z + 1) with z = exp(i Omega dt): a linear system driven at
    Omega and sampled N = ``steps_per_period`` times a period settles on exactly the
    continuous steady state at

        Omega_hat = (2/dt) tan(Omega dt / 2) = Omega (N / pi) tan(pi / N),

    above Omega by (pi/N)^2 / 3 to leading order (the period error (omega dt)^2 / 12 of every
    mode, seen from the forcing).

    Parameters
    ----------
    omega : float or ndarray, keyword
        Omega, rad/s.
    steps_per_period : int or ndarray, keyword
        N >= 3.

    Returns
    -------
    float or ndarray
        Omega_hat, rad/s.
    """
    n = np.asarray(steps_per_period, float)
    return np.asarray(omega, float) * n / np.pi * np.tan(np.pi / n)


class Newmark:
    """Newmark integrator with banded Newton solves.

    Parameters
    ----------
    mass, damping : scipy.sparse matrix, shape (n, n)
    mass_band, damping_band : ndarray, shape (10, n)
        The same matrices in LAPACK band storage (:meth:`Assembler.band`).
    force : callable ``force(q, v, t) -> ndarray (n,)``
        Internal minus external force f(q, v, t) (v = dq/dt).
    tangent_band : callable ``tangent_band(q, v, t) -> (ndarray (10, n), ndarray (10, n) or None)``
        df/dq and df/dv in band storage (None: f does not depend on v).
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
        self._last_step: np.ndarray | None = None  # q_{n+1} - q_n of the last step
        self._beyond = False  # an iterate of this step passed the limit
        empty = np.zeros(0)
        self._start: tuple[np.ndarray, np.ndarray, np.ndarray] = (empty, empty, empty)  # (q_n, v_n, a_n)
        self.iterations = 0
        self.factorisations = 0

    def initial_acceleration(self, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """a0 from M a0 = -D v0 - f(q0, v0, t0)."""
        rhs = -(self._D @ v) - self.force(q, v, t)
        return BandedLU(self._mass_band).solve(rhs)

    def effective_tangent(self, q: np.ndarray, t: float) -> np.ndarray:
        """dr/dq of the equation of the step last begun by :meth:`step`, at q, in band storage
        (module docstring)."""
        v, _ = self._kinematics(q, *self._start)
        stiffness, rate = self.tangent_band(q, v, t)
        band = self._inertia_band + stiffness
        return band if rate is None else band + self._c1 * rate

    def residual(self, q: np.ndarray, t: float) -> np.ndarray:
        """r(q) of the equation of the step last begun by :meth:`step` (module docstring), shape (n,)."""
        v, a = self._kinematics(q, *self._start)
        return self._M @ a + self._D @ v + self.force(q, v, t)

    def _refactor(self, q: np.ndarray, t: float) -> None:
        self._lu = BandedLU(self.effective_tangent(q, t))
        self.factorisations += 1

    def _kinematics(self, q, q0, v0, a0):
        dt, g, b = self.dt, self.gamma, self.beta
        a = self._c0 * (q - q0 - dt * v0) - (0.5 / b - 1.0) * a0
        v = v0 + dt * ((1.0 - g) * a0 + g * a)
        return v, a

    def step(self, q0: np.ndarray, v0: np.ndarray, a0: np.ndarray, t0: float):
        """One step from t0 to t0 + dt; returns (q, v, a).

        Newton starts from the Taylor predictor q0 + dt v0 + dt^2/2 a0, else from
        q0 + dt v0, else from q0, taking only guesses in which no DOF moves from q0 by
        more than twice its move in the last step (plus 1 % of the largest move; on the
        first step the acceleration term must stay within dt v0): the predictor cannot
        jump far beyond the last converged state.  A velocity or acceleration far off the
        motion (a sudden load on the stiff DOFs of a coarse mesh, and the step-to-step
        oscillation of those DOFs that follows, in which dt v and dt^2 a exceed the
        displacements by the factor omega dt of those modes) would otherwise throw the
        first guess into the softening range of the section law, where Newton can
        converge on a spurious root of the step equation.

        Raises
        ------
        SolverError
            Newton does not converge from any start, or the state stops being finite.
        """
        dt, t = self.dt, t0 + self.dt
        self._start = (q0, v0, a0)
        c2 = 0.5 / self.beta - 1.0
        base = q0 + dt * v0
        b = -(self._M @ (self._c0 * base + c2 * a0)) + self._D @ (
            v0 + dt * (1.0 - self.gamma) * a0 - self.gamma * dt * (self._c0 * base + c2 * a0))
        self.scale = max(self.scale, float(np.max(np.abs(q0))))
        move, jump = dt * v0, 0.5 * dt * dt * a0
        if self._last_step is None:  # first step: the acceleration term within dt v0
            guesses = ([base + jump] if np.all(np.abs(jump) <= np.abs(move)) else []) + [base, q0]
            reach = None
        else:  # no DOF may move much further than it moved in the last step
            last = np.abs(self._last_step)
            reach = 2.0 * last + 0.01 * float(np.max(last))
            guesses = [guess for guess, d in ((base + jump, move + jump), (base, move))
                       if np.all(np.abs(d) <= reach)] + [q0]
        self._beyond = False
        for i, guess in enumerate(guesses):
            q = self._newton(guess, b, t)
            # a root far beyond that reach from an extrapolated guess is suspect: retry closer
            if q is not None and (i + 1 == len(guesses) or reach is None
                                  or np.all(np.abs(q - q0) <= 2.0 * reach)):
                v, a = self._kinematics(q, q0, v0, a0)
                self._last_step = q - q0
                return q, v, a
        if self._beyond:
            raise SolverError(f"the time integration diverged at t = {t:.6g} s "
                              f"(a DOF exceeds {self.limit:g})")
        raise SolverError(f"Newton's method did not converge at t = {t:.6g} s "
                          f"({self.max_iterations} iterations); the response may be diverging")

    def _correction(self, q: np.ndarray, b: np.ndarray, t: float):
        """Newton correction at q with the current factors, or None if not finite."""
        assert self._lu is not None  # factored by the step that calls this
        v, _ = self._kinematics(q, *self._start)
        dq = self._lu.solve(-(self._A @ q + b + self.force(q, v, t)))
        return dq if np.all(np.isfinite(dq)) else None

    def _newton(self, q: np.ndarray, b: np.ndarray, t: float):
        """Solve A q + b + f(q, t) = 0 from q; None if it does not converge.

        A damped Newton iteration with the natural monotonicity test: a step q + lam dq is
        accepted when the next correction is smaller than the current one; otherwise the
        factors are refreshed at q (if they were built elsewhere) or lam is halved.  So an
        iterate cannot run away into the softening range of the law, where the tangent
        loses its definiteness and the residual grows.
        """
        try:
            return self._damped_newton(q, b, t)
        except SolverError:  # singular factors at some iterate
            self._lu = None
            return None

    def _damped_newton(self, q, b, t):
        if self._lu is None:
            self._refactor(q, t)
        fresh = False  # factors built at the current iterate
        dq = self._correction(q, b, t)
        if dq is None:
            self._lu = None
            return None
        size, previous, lam = float(np.max(np.abs(dq))), np.nan, 1.0
        for k in range(self.max_iterations):
            self.iterations += 1
            scale = max(self.scale, float(np.max(np.abs(q + dq))))
            # remaining error of a linearly contracting iteration: rho / (1 - rho) * size
            remaining = size if not size < previous else size * size / (previous - size)
            if lam == 1.0 and (remaining <= self.tol * scale or (k >= 3 and size < 1e-7 * scale)):
                q = q + dq  # converged, or stalled at the round-off floor of a fine mesh
                if float(np.max(np.abs(q))) > self.limit:
                    self._beyond = True
                    return None
                self.scale = max(self.scale, float(np.max(np.abs(q))))
                return q
            trial = q + lam * dq
            following = None
            if float(np.max(np.abs(trial))) > self.limit:
                self._beyond = True
            else:
                following = self._correction(trial, b, t)
            if following is not None and float(np.max(np.abs(following))) < (1.0 - 0.25 * lam) * size:
                q, dq, previous = trial, following, lam * size
                size, fresh = float(np.max(np.abs(dq))), False
                lam = min(1.0, 2.0 * lam)
                if size > 0.25 * previous or k >= 4:  # slow contraction: fresh tangent
                    self._refactor(q, t)
                    dq, fresh = self._correction(q, b, t), True
                    if dq is None:
                        break
                    size = float(np.max(np.abs(dq)))
            elif not fresh:  # the old factors mislead: refresh them here and retry
                self._refactor(q, t)
                dq, fresh, lam, previous = self._correction(q, b, t), True, 1.0, np.nan
                if dq is None:
                    break
                size = float(np.max(np.abs(dq)))
            else:
                lam *= 0.5
                if lam < 1.0 / 1024:
                    break
        self._lu = None
        return None


def _operator(matrix: sp.spmatrix):
    """A dense array for small matrices (faster products), CSR otherwise."""
    return matrix.toarray() if matrix.shape[0] <= DENSE_LIMIT else matrix.tocsr()
