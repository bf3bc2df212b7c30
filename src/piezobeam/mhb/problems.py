"""The continuation problems of the balance: forced in frequency, forced in voltage, free.

Each wraps a :class:`~piezobeam.mhb.balance.Balance` into the interface of
:mod:`piezobeam.mhb.continuation`; the unknown vector is y = (x, parameter[, ...]).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

__all__ = ["FrequencyProblem", "VoltageProblem", "FreeProblem"]


def _hstack(a, *columns):
    cols = np.column_stack(columns)
    if sp.issparse(a):
        return sp.hstack([a, sp.csc_matrix(cols)], format="csc")
    return np.hstack([a, cols])


class _Forced:
    """Common part: y = (x, lambda); amplitude guard and messages."""

    def __init__(self, balance, *, bounds, x_scale, parameter_scale, amplitude_limit=None):
        self.balance = balance
        self.bounds = (float(bounds[0]), float(bounds[1]))
        self.monitor = np.zeros(balance.size + 1)
        self.monitor[-1] = 1.0
        self.x_scale = float(x_scale) if x_scale > 0 else 1.0  # a zero start (no forcing) has no scale
        self.parameter_scale = float(parameter_scale)
        self.amplitude_limit = amplitude_limit

    def scale(self, y):
        s = np.full(y.size, max(self.x_scale, float(np.linalg.norm(y[:-1]))))
        s[-1] = self.parameter_scale
        return s

    def amplitude(self, y):
        c = self.balance.output_coefficients(y[: self.balance.size])
        return float(math.hypot(c[1], c[2])) if c.size > 1 else 0.0

    def describe(self, y):
        omega, voltage = self.state(y)
        return (f"frequency {omega / (2 * math.pi):.6g} Hz, voltage {voltage:.6g} V, "
                f"amplitude {self.amplitude(y):.4g} m")

    def guard(self, y):
        if self.amplitude_limit is not None and self.amplitude(y) > self.amplitude_limit:
            return f"amplitude limit {self.amplitude_limit:g} m exceeded at {self.describe(y)}"
        return None


class FrequencyProblem(_Forced):
    """R(x, Omega) = 0 at fixed voltage; y = (x, Omega), Omega in rad/s."""

    def __init__(self, balance, *, voltage, **kw):
        super().__init__(balance, **kw)
        self.voltage = float(voltage)

    def state(self, y):
        return float(y[-1]), self.voltage

    def evaluate(self, y):
        x, omega = y[:-1], y[-1]
        b = self.balance
        R, J = b._evaluate(x, omega, self.voltage, True)
        return R, _hstack(J, b._d_omega(x, omega, self.voltage, True))


class VoltageProblem(_Forced):
    """R(x, U) = 0 at fixed Omega; y = (x, U), U in V."""

    def __init__(self, balance, *, omega, **kw):
        super().__init__(balance, **kw)
        self.omega = float(omega)

    def state(self, y):
        return self.omega, float(y[-1])

    def evaluate(self, y):
        x, voltage = y[:-1], y[-1]
        b = self.balance
        R, J = b._evaluate(x, self.omega, voltage, True)
        return R, _hstack(J, b._d_voltage(x, self.omega, voltage))


class FreeProblem:
    """Free undamped periodic motions (D = 0, U = 0); y = (x, omega, xi).

    Equations: R_0(x, omega) + xi omega (nabla (x) M) x = 0 (the unfolding term xi M q' vanishes
    on every periodic solution of the conservative system) and the phase condition
    phi^T M Qs_1 = 0 (the velocity of the mode's harmonic 1 vanishes at tau = 0).
    The monitored quantity is the output's cos-1 coefficient, oriented so that it grows.
    """

    def __init__(self, balance, *, shape, omega0, bounds, x_scale):
        self.balance = balance
        n, size = balance.n, balance.size
        M = balance.mass
        self.phase_row = np.zeros(size + 2)
        self.phase_row[2 * n: 3 * n] = np.asarray(M @ shape).ravel()
        self.monitor = np.zeros(size + 2)
        sign = 1.0 if balance.model.output @ shape >= 0 else -1.0
        self.monitor[n: 2 * n] = sign * np.asarray(balance.model.output, dtype=float)
        self.bounds = (float(bounds[0]), float(bounds[1]))
        self.omega0 = float(omega0)
        self.x_scale = float(x_scale)

    def scale(self, y):
        s = np.full(y.size, max(self.x_scale, float(np.linalg.norm(y[:-2]))))
        s[-2:] = self.omega0
        return s

    def state(self, y):
        return float(y[-2]), 0.0

    def evaluate(self, y):
        b = self.balance
        x, omega, xi = y[:-2], y[-2], y[-1]
        nm = b._nabla_mass
        R, J = b._evaluate(x, omega, 0.0, False)
        G = np.append(R + xi * omega * (nm @ x), self.phase_row @ y)
        jx = J + xi * omega * nm
        top = _hstack(jx, b._d_omega(x, omega, 0.0, False) + xi * (nm @ x), omega * (nm @ x))
        Gy = sp.vstack([top, sp.csr_matrix(self.phase_row[None, :])], format="csc") if sp.issparse(top) \
            else np.vstack([top, self.phase_row[None, :]])
        return G, Gy

    def amplitude(self, y):
        c = self.balance.output_coefficients(y[: self.balance.size])
        return float(math.hypot(c[1], c[2]))

    def describe(self, y):
        return f"frequency {y[-2] / (2 * math.pi):.6g} Hz, amplitude {self.amplitude(y):.4g} m"

    def guard(self, y):
        return None
