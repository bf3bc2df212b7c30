"""One steady-state run: Newmark period by period from a chosen initial state.

After every period the fundamental amplitude A_k of w at the output point is taken
from that period's samples.  The slowest transient decays by r = exp(-sigma T) per
period (sigma = alpha/2 + beta omega_1^2/2, the Rayleigh decay rate of the first mode),
so |A_k - A_{k-1}| / (A_k (1 - r)) estimates the remaining relative distance to the
steady state; the run has *settled* once that estimate stays below ``tol`` for
``settle_periods`` periods in a row.  The non-linear material damping (:mod:`.damping`) is
part of the force; it only speeds the decay, so the Rayleigh r keeps the estimate on the
safe side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import PiezobeamError, SolverError
from ..mhb.fourier import period_phasors
from .harmonic import FEHarmonicBalance, harmonic_balance
from .linear import harmonic_response
from .model import FEModel
from .modes import fe_modes
from .newmark import Newmark, warped_frequency

__all__ = ["Run", "RunResult", "STARTS", "initial_state", "decay_per_period"]


def _from_rest(model, omega, voltage, dt, harmonics, guess):
    zero = np.zeros(model.n)
    return None, zero, zero.copy(), None


def _from_linear(model, omega, voltage, dt, harmonics, guess, hb=None):
    """The linear steady state at the frequency Newmark's trapezoidal rule resolves."""
    warped = warped_frequency(omega=omega, steps_per_period=2 * np.pi / (omega * dt))
    Q = voltage * harmonic_response(model, omega=warped)
    return hb, Q.real, (1j * warped * Q).real, (-warped * warped * Q).real


def _from_balance(model, omega, voltage, dt, harmonics, guess):
    """The harmonic balance (from ``guess``), or the linear state if it fails."""
    hb = harmonic_balance(model, omega=omega, voltage=voltage, harmonics=harmonics, time_step=dt, start=guess)
    if hb.success:
        return (hb, *hb.state(0.0))
    return _from_linear(model, omega, voltage, dt, harmonics, guess, hb)


# How each named start builds the initial state.
STARTS = {"hb": _from_balance, "linear": _from_linear, "rest": _from_rest}


def initial_state(model, omega, voltage, dt, steps, harmonics, start):
    """(balance or None, q0, v0, a0); a0 None means: from the equation of motion.

    ``start`` is a key of :data:`STARTS` or an :class:`FEHarmonicBalance` to start the
    balance from.
    """
    if isinstance(start, FEHarmonicBalance):
        begin, guess = _from_balance, start
    else:
        try:
            begin, guess = STARTS[start], None
        except (KeyError, TypeError):
            raise PiezobeamError(f"unknown start {start!r}; expected {', '.join(STARTS)} "
                                 "or a harmonic balance") from None
    if voltage == 0:
        begin = _from_rest
    return begin(model, omega, voltage, dt, harmonics, guess)


def decay_per_period(model: FEModel, omega: float) -> float:
    """r = exp(-sigma T) of the first mode under Rayleigh damping."""
    d = model.system.damping
    w1 = float(fe_modes(model, count=1).omega[0])
    sigma = 0.5 * d.alpha + 0.5 * d.beta * w1**2
    return float(np.exp(-sigma * 2 * np.pi / omega))


@dataclass(frozen=True, eq=False)
class RunResult:
    """What one run leaves: the last period and the amplitude history."""

    success: bool
    message: str
    settled: bool
    history: np.ndarray  # fundamental amplitude per period, m
    time: np.ndarray  # the last period, s, shape (steps + 1,)
    deflection: np.ndarray  # w(point) over it, m
    coefficients: np.ndarray  # complex Fourier coefficients c_h of w(point), h = 0 ..
    peak_strain: float
    input_energy: float
    dissipated_energy: float  # Rayleigh and the non-linear material damping, J
    steps: int
    loss_energy: float = 0.0  # the non-linear material damping's part, J

    @property
    def periods(self) -> int:
        return len(self.history)


class Run:
    """Period-by-period integration at one frequency and voltage."""

    def __init__(self, model: FEModel, omega: float, voltage: float, point: float, steps: int):
        self.model, self.omega, self.voltage, self.point = model, omega, voltage, point
        self.dt, self.steps = 2 * np.pi / omega / steps, steps
        self.row = model.interpolation([point])[0]
        self.newmark = Newmark(model.mass, model.damping, model.mass_band, model.damping_band,
                               self._force, self._tangent, self.dt,
                               limit=max(model.mesh.length, 1.0))
        self.history: list[float] = []
        self.settled = False
        self.Q: Any = None  # the last period's DOFs and velocities once run
        self.V: Any = None
        self.last = None

    def _U(self, t):
        if np.ndim(t) == 0:
            return self.voltage * math.cos(self.omega * t)
        return self.voltage * np.cos(self.omega * t)

    def _force(self, q, v, t):
        f = self.model.internal_force(q, self._U(t))
        loss = self.model.material_damping
        return f if loss is None else f + loss.force(q, v)

    def _tangent(self, q, v, t):
        stiffness = self.model.tangent_band(q, self._U(t))
        loss = self.model.material_damping
        if loss is None:
            return stiffness, None
        dq, dv = loss.element_jacobians(q, v)
        band = self.model.assembler.band
        return stiffness + band(dq), band(dv)

    def __call__(self, q, v, a, periods, tol, settle_periods, min_periods) -> RunResult:
        """Integrate from (q, v, a) at t = 0 (a None: from the equation of motion)."""
        try:
            self._integrate(q, v, a, periods, decay_per_period(self.model, self.omega), tol,
                            settle_periods, min_periods)
        except SolverError as err:
            return self._failed(str(err))
        return self._summary()

    def _integrate(self, q, v, a, periods, r, tol, settle_periods, min_periods):
        nm, factor = self.newmark, 1.0 / max(1.0 - r, 1e-6)
        if a is None:
            a = nm.initial_acceleration(q, v, 0.0)
        calm, t, limit = 0, 0.0, self.model.mesh.length
        for k in range(periods):
            Q, V = np.empty((self.steps + 1, self.model.n)), np.empty((self.steps + 1, self.model.n))
            Q[0], V[0] = q, v
            for i in range(self.steps):
                self.last = (q, t)
                q, v, a = nm.step(q, v, a, t)
                t = (k * self.steps + i + 1) * self.dt
                Q[i + 1], V[i + 1] = q, v
            self.Q, self.V = Q, V
            w = Q @ self.row
            if np.max(np.abs(w)) > limit:
                raise SolverError(f"the response diverged: |w| exceeds the beam length after {k + 1} periods")
            self.history.append(float(abs(period_phasors(w[:-1])[1])))
            if len(self.history) > 1:
                A, A0 = self.history[-1], self.history[-2]
                distance = abs(A - A0) * factor / A if A > 0 else (0.0 if A0 == 0 else np.inf)
                calm = calm + 1 if distance < tol else 0
            if calm >= settle_periods and len(self.history) >= min_periods:
                self.settled = True
                return

    def _failed(self, message: str) -> RunResult:
        if self.last is not None:
            message += self.model.softening_note(*self._last_state())
        empty = np.array([])
        return RunResult(False, message, False, np.array(self.history), empty, empty,
                         np.full(4, np.nan), np.nan, np.nan, np.nan, self.steps, np.nan)

    def _last_state(self):
        q, t = self.last
        return q, self._U(t)

    def _summary(self) -> RunResult:
        w = self.Q @ self.row
        e_in, e_out, e_loss = self._energies()
        n = len(self.history)
        message = f"settled after {n} periods" if self.settled else f"not settled after {n} periods"
        return RunResult(True, message, self.settled, np.array(self.history),
                         np.arange(self.steps + 1) * self.dt, w, period_phasors(w[:-1]),
                         float(np.max(self.model.peak_strain(self.Q))), e_in, e_out, self.steps, e_loss)

    def _energies(self) -> tuple[float, float, float]:
        """Electrical work, dissipation and its non-linear material part over the last period.

        Newmark's discrete energy balance: with gamma = 1/2, beta = 1/4 the step is
        q_{n+1} - q_n = dt v_mid, so a force f does the work (q_{n+1} - q_n) . (f_n + f_{n+1}) / 2
        in a step; Rayleigh damping dissipates dt v_mid . D v_mid.
        """
        U = self._U(np.arange(self.steps + 1) * self.dt)
        dq = np.diff(self.Q, axis=0)

        def work(f):
            return float(np.sum(dq * 0.5 * (f[1:] + f[:-1])))

        e_in = work(self.model.internal_force(self.Q, 0.0) - self.model.internal_force(self.Q, U))
        v_mid = 0.5 * (self.V[1:] + self.V[:-1])
        e_out = float(self.dt * np.sum(v_mid * (self.model.damping @ v_mid.T).T))
        loss = self.model.material_damping
        e_loss = 0.0 if loss is None else work(loss.force(self.Q, self.V))
        return e_in, e_out + e_loss, e_loss

