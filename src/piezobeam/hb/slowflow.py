"""The averaged (slow-flow) dynamics of eq. (26): where a state goes, not only where it rests.

With p = a(t) cos(Omega t) + b(t) sin(Omega t) the first-order averaged equations are

    a' = R_s(a, b) / (2 m Omega),   b' = -R_c(a, b) / (2 m Omega)

(:mod:`piezobeam.hb.stability`, R the balance residual; with non-linear damping D becomes
D + E (a^2 + b^2), the first harmonic of mu2 p^2 p' + mu3 p'^3 averaged over a period).  Their equilibria are the
single-harmonic steady states and their linearisation is the slow-flow stability, so the
state a slowly swept oscillator settles on after a fold is the equilibrium this flow
reaches from the fold state.  The flow knows nothing about piezoceramics: it takes the
residual of :func:`~piezobeam.hb.balance.balance_residual` for any oscillator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .balance import balance_terms, damping_slope, residual_components
from .steady import harmonic_balance

__all__ = ["Settled", "settle"]

_CHUNK = 2.0  # time constants 2 m / d integrated between convergence checks
_MAX_TIME = 4000.0  # time constants before giving up (a fold's bottleneck is slow)
_SNAP = 1e-3  # a state this close (relative) to a stable steady state has reached it
_STEP = 0.1  # RK4 step times the fastest slow-flow rate

_residual = njit(cache=True)(residual_components)


@njit(cache=True)
def _run(k, D, F, G, eps1, E, w2, a, b, h, n_steps, targets, snap_at, bound):
    """RK4 on the slow flow from (a, b); stops at a target (returns its index), at |z| > bound
    (-2) or after n_steps (-1)."""
    for step in range(n_steps):
        rc, rs = _residual(k, D, F, G, eps1, a, b, E)
        ka, kb = rs / w2, -rc / w2
        rc, rs = _residual(k, D, F, G, eps1, a + 0.5 * h * ka, b + 0.5 * h * kb, E)
        la, lb = rs / w2, -rc / w2
        rc, rs = _residual(k, D, F, G, eps1, a + 0.5 * h * la, b + 0.5 * h * lb, E)
        ma, mb = rs / w2, -rc / w2
        rc, rs = _residual(k, D, F, G, eps1, a + h * ma, b + h * mb, E)
        na, nb = rs / w2, -rc / w2
        a += h * (ka + 2 * la + 2 * ma + na) / 6
        b += h * (kb + 2 * lb + 2 * mb + nb) / 6
        r = math.hypot(a, b)
        if not r < bound:
            return -2, a, b
        if step % 64 == 0:
            for i in range(targets.shape[0]):
                t = targets[i]
                if math.hypot(a - t.real, b - t.imag) <= snap_at[i]:
                    return i, a, b
    return -1, a, b
@dataclass(frozen=True)
class Settled:
    """The end of a slow-flow run.

    Attributes
    ----------
    amplitude, phase : float
        The stable steady state reached, p = A cos(Omega t - phi) (NaN if none).
    success : bool
        False when the flow left every bounded state or did not settle within the limit.
    message : str
    time_constants : float
        Slow time integrated, in units of 2 m / d.
    """

    amplitude: float
    phase: float
    success: bool
    message: str
    time_constants: float

    @property
    def phasor(self) -> complex:
        """a + i b = A exp(i phi)."""
        return complex(self.amplitude * np.exp(1j * self.phase)) if self.success else complex(np.nan)


def settle(osc, *, omega, voltage, start, bound=None) -> Settled:
    """Integrate the slow flow at fixed (Omega, U0) from ``start`` until a stable state is reached.

    Parameters
    ----------
    osc : SingleModeOscillator
        Needs damping d > 0 (the flow's time constant is 2 m / d).
    omega : float, keyword
        Omega, rad/s.
    voltage : float, keyword
        U0, V.
    start : complex, keyword
        a + i b of the initial state (units of p).
    bound : float, optional
        |a + i b| beyond which the flow counts as running away (default 100 times the
        largest steady amplitude at this point, or of |start|).

    Returns
    -------
    Settled
        The steady state of :func:`~piezobeam.hb.harmonic_balance` the flow converged to.
    """
    if osc.d <= 0:
        return Settled(np.nan, np.nan, False, "the slow flow needs damping", 0.0)
    states = harmonic_balance(osc, omega=omega, voltage=voltage)
    A, phase, stable = states.modal_amplitude.ravel(), states.phase.ravel(), states.stable.ravel()
    keep = stable & (A >= 0)
    targets = np.ascontiguousarray((A * np.exp(1j * phase))[keep], dtype=complex)
    scale = max(float(np.nanmax(A, initial=0.0)), abs(start))
    bound = 100.0 * scale if bound is None else float(bound)
    # p = 0 (a state when f U0 = 0) is reached within _SNAP of the scale
    snap_at = np.where(targets == 0, _SNAP * scale, _SNAP * np.abs(targets))
    k, D, F, G = (float(v) for v in balance_terms(osc, omega=omega, voltage=voltage))
    E = float(damping_slope(osc, omega=omega))
    tau = 2 * osc.m / osc.d
    w2 = 2 * osc.m * omega
    a, b = float(start.real), float(start.imag)
    elapsed = 0.0
    while elapsed < _MAX_TIME:
        r = 2 * max(scale, math.hypot(a, b))
        rate = (abs(k) + D + (2.25 * abs(osc.eps1) + 3 * E) * r * r + 1.5 * abs(G) * r) / w2
        h = min(_STEP / rate, 0.1 * tau)
        n = max(1, int(round(_CHUNK * tau / h)))
        i, a, b = _run(k, D, F, G, osc.eps1, E, w2, a, b, h, n, targets, snap_at, bound)
        elapsed += n * h / tau
        if i == -2:
            return Settled(np.nan, np.nan, False, "the state runs away (no bounded state reached)", elapsed)
        if i >= 0:
            return Settled(float(abs(targets[i])), float(np.angle(targets[i])), True, "settled", elapsed)
    return Settled(np.nan, np.nan, False, f"not settled within {_MAX_TIME:g} time constants", elapsed)
