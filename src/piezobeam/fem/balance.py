"""Residual and banded Jacobian of the harmonic balance on the FE DOFs (AFT).

Unknowns X, shape (m, n), m = 2H + 1: rows Q0, Qc1, Qs1, ..., QcH, QsH.  With the
unknowns ordered DOF by DOF, (i, a) -> i m + a, the Jacobian inherits the band of the
beam matrices: DOFs i and j couple only for |i - j| <= 3, so its half-bandwidth is
4m - 1 and it is assembled element by element straight into LAPACK band storage,

    J_e[s, a, b] = sum_k P[k, a] E[k, b] k_e(t_k)[s] + M_e[s] Lm[a, b] + D_e[s] Ld[a, b],

k_e(t) the element tangent at the time samples, Lm and Ld the harmonic patterns of the
inertia (-w_h^2) and damping (+-w_h) terms.  The non-linear material damping
f_d(q, v) (:mod:`.damping`) is sampled with v(t_k) = V @ X (V the derivative of E at the
balance's frequencies) and adds P^T f_d to R and sum_k P[k, a] V[k, b] c_e(t_k)[s] to J_e
(c_e = d f_d / d v per element; its d/dq part joins k_e).  Cost and memory grow linearly
with the mesh.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

from .._frequency import keyword_arguments
from .assembly import HALF_BAND
from .model import FEModel
from .modes import rigid_mode_count

__all__ = ["Balance"]


class Balance:
    """The balance of ``model`` at ``omega`` (rad/s) with H harmonics and ``samples`` AFT points.

    ``frequencies`` are the circular frequencies of harmonics 1..H in the inertia and
    damping terms: h Omega, or (2/dt) tan(h Omega dt / 2) for the Newmark scheme of step dt.
    Everything after the model is keyword-only, ``Balance(model, omega=, harmonics=,
    samples=)``, and so is the voltage of the methods (``residual(X, voltage=)``); a positional
    frequency or voltage raises :class:`~piezobeam.errors.PiezobeamError`.  The check (about a
    microsecond a call) is nothing beside a band assembly, so Newton calls the public methods.
    """

    @keyword_arguments(positional=2)
    def __init__(self, model: FEModel, *, omega: float, harmonics: int, samples: int, time_step=None):
        self.model, self.H, self.n = model, harmonics, model.n
        self.m = m = 2 * harmonics + 1
        h = np.arange(1, harmonics + 1)
        if time_step is None:
            self.frequencies = h * omega
        else:
            self.frequencies = 2.0 / time_step * np.tan(0.5 * h * omega * time_step)
        theta = 2 * np.pi * np.arange(samples) / samples
        cols = [np.ones(samples)]
        for order in h:
            cols += [np.cos(order * theta), np.sin(order * theta)]
        self.E = np.stack(cols, axis=1)  # (N, m): q(t_k) = E @ X
        rates = [np.zeros(samples)]
        for order, w in zip(h, self.frequencies):
            rates += [-w * np.sin(order * theta), w * np.cos(order * theta)]
        self.V = np.stack(rates, axis=1)  # (N, m): v(t_k) = V @ X
        weights = np.full(m, 2.0 / samples)
        weights[0] = 1.0 / samples
        self.P = self.E * weights  # Fourier coefficients of f: P^T f(t)
        self.cos_theta = np.cos(theta)
        self.Lm, self.Ld = np.zeros((m, m)), np.zeros((m, m))
        for k, w in enumerate(self.frequencies, start=1):
            c, s = 2 * k - 1, 2 * k
            self.Lm[c, c] = self.Lm[s, s] = -w * w
            self.Ld[c, s], self.Ld[s, c] = w, -w
        self.PE = np.einsum("ka,kb->kab", self.P, self.E).reshape(samples, m * m)
        self.PV = np.einsum("ka,kb->kab", self.P, self.V).reshape(samples, m * m)
        self._band_setup(omega=omega)

    def _band_setup(self, *, omega: float):
        asm, m = self.model.assembler, self.m
        rows = asm._rows[:, None, None] * m + np.arange(m)[:, None]
        cols = asm._cols[:, None, None] * m + np.arange(m)[None, :]
        self.bw = (HALF_BAND + 1) * m - 1
        size = self.n * m
        self._flat = ((self.bw + rows - cols) * size + cols).ravel()
        self._entries = asm._entries
        self._shape = (2 * self.bw + 1, size)
        mass = self.model._element_mass.reshape(-1)[self._entries]
        damp = self.model._element_damping.reshape(-1)
        Lm = self.Lm.copy()
        if rigid_mode_count(self.model.system):
            # the mean of a free body is arbitrary along its rigid modes (f_int does no work
            # on them): a small mass term in the Jacobian alone keeps Newton from moving it
            Lm[0, 0] = -1e-6 * omega**2
        self._linear = (mass[:, None, None] * Lm + damp[self._entries][:, None, None] * self.Ld).ravel()

    @keyword_arguments(positional=2)
    def residual(self, X: np.ndarray, *, voltage: float, q=None) -> np.ndarray:
        """R, shape (m, n): balance of inertia, damping and f_int for every harmonic."""
        q = self.E @ X if q is None else q
        f = self.model.internal_force(q, voltage * self.cos_theta)
        loss = self.model.material_damping
        if loss is not None:
            f = f + loss.force(q, self.V @ X)
        MX = (self.model.mass @ X.T).T
        DX = (self.model.damping @ X.T).T
        return self.Lm @ MX + self.Ld @ DX + self.P.T @ f

    @keyword_arguments(positional=2)
    def jacobian_band(self, X: np.ndarray, *, voltage: float, q=None) -> np.ndarray:
        """dR/dX in band storage for the DOF-major ordering, shape (2 bw + 1, n m)."""
        q = self.E @ X if q is None else q
        ke = self.model.element_tangents(q, voltage * self.cos_theta)  # (N, ne, 16)
        N = ke.shape[0]
        blocks = self.PE.T @ ke.reshape(N, -1)
        loss = self.model.material_damping
        if loss is not None:
            dq, dv = loss.element_jacobians(q, self.V @ X)
            blocks += self.PE.T @ dq.reshape(N, -1) + self.PV.T @ dv.reshape(N, -1)
        blocks = blocks.reshape(self.m, self.m, -1)  # (a, b, e*16)
        nl = blocks[:, :, self._entries].transpose(2, 0, 1).ravel()
        data = np.bincount(self._flat, weights=nl + self._linear, minlength=self._shape[0] * self._shape[1])
        return data.reshape(self._shape)

    @keyword_arguments(positional=2)
    def newton_step(self, X: np.ndarray, *, voltage: float) -> np.ndarray:
        """dX from J dX = -R."""
        q = self.E @ X
        R = self.residual(X, voltage=voltage, q=q)
        J = self.jacobian_band(X, voltage=voltage, q=q)
        dX = solve_banded((self.bw, self.bw), J, -R.T.ravel(), check_finite=False)
        return dX.reshape(self.n, self.m).T

    @keyword_arguments(positional=2)
    def newton(self, X: np.ndarray, *, voltage: float, tol: float, max_iterations: int):
        """Newton's method from X; returns (X, converged, iterations).

        Converged: max|dX| <= tol max|X|, or the steps have stalled below 1e-5 max|X| (the
        round-off floor of fine meshes, which grows like eps (l / h)^4).
        """
        previous = np.inf
        for k in range(1, max_iterations + 1):
            try:
                dX = self.newton_step(X, voltage=voltage)
            except (np.linalg.LinAlgError, ValueError):
                return X, False, k
            X = X + dX
            size, scale = np.max(np.abs(dX)), np.max(np.abs(X))
            if not np.isfinite(size):
                return X, False, k
            if size <= tol * scale or size == 0.0 or (size > 0.5 * previous and size < 1e-5 * scale):
                return X, True, k
            previous = size
        return X, False, max_iterations
