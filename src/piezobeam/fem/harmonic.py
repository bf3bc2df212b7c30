"""Harmonic balance on the FE DOFs (alternating frequency-time), U = U0 cos(Omega t).

q(t) = Q0 + sum_{h=1..H} (Qc_h cos h theta + Qs_h sin h theta), theta = Omega t.  The
inertia and damping terms are balanced analytically; f_int(q(t), U(t)) is sampled at
``samples`` points of a period and projected back (AFT), its Jacobian from the element
tangents at the same points, assembled as a band (:mod:`~piezobeam.fem.balance`).
Newton's method with voltage continuation solves the balance.

With ``time_step`` set, every harmonic's frequency h Omega in the inertia and damping
terms is replaced by (2/dt) tan(h Omega dt / 2): the balance then describes (up to the
harmonics kept) the periodic orbit of the Newmark average-acceleration scheme with that
step, which is how :func:`~piezobeam.fem.response.fe_response` starts the time
integration next to the orbit it converges to.  The non-linear material damping of lossy
sections (:mod:`~piezobeam.fem.damping`) is balanced with the rest of the force, its
velocity taken at the same (warped) frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._frequency import keyword_arguments, to_omega
from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from .balance import Balance
from .linear import harmonic_response
from .model import FEModel

__all__ = ["FEHarmonicBalance", "harmonic_balance"]


@dataclass(frozen=True, eq=False)
class FEHarmonicBalance(ResultMixin):
    """A harmonic-balance solution on the FE DOFs.

    Attributes
    ----------
    coefficients : ndarray, shape (2H + 1, n)
        Q0, Qc1, Qs1, ..., QcH, QsH (m and rad).
    omega : float
        Omega, rad/s.
    voltage : float
        U0, V.
    frequencies : ndarray, shape (H,)
        The circular frequencies used for the harmonics in the inertia/damping terms
        (h Omega, or their Newmark-warped values).
    success : bool
    message : str
    iterations : int
    model : FEModel
    """

    coefficients: np.ndarray
    omega: float
    voltage: float
    frequencies: np.ndarray
    success: bool
    message: str
    iterations: int
    model: FEModel = field(repr=False)

    _counters = ("iterations",)

    @property
    def harmonics(self) -> int:
        return (self.coefficients.shape[0] - 1) // 2

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict:
        """``omega`` (rad/s), ``frequency_hz``, ``voltage_v``, ``harmonics``, ``success``,
        ``status``, ``message``, ``iterations`` (the coefficients are left out: one row per
        DOF)."""
        return json_value(self._core() | self.counters | {
            "omega": self.omega, "frequency_hz": self.omega / (2 * np.pi), "voltage_v": self.voltage,
            "harmonics": self.harmonics})

    def plot(self, ax=None, points: int = 401):
        """Amplitude of each harmonic of w along the beam (mm); returns the Axes."""
        ax = new_axes(ax)
        x = np.linspace(0.0, self.model.mesh.length, points)
        w = self.model.interpolation(x) @ self.coefficients.T
        ax.plot(1e3 * x, 1e3 * np.abs(w[:, 0]), label="mean")
        for h in range(1, self.harmonics + 1):
            ax.plot(1e3 * x, 1e3 * np.hypot(w[:, 2 * h - 1], w[:, 2 * h]), label=f"harmonic {h}")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("amplitude (mm)")
        ax.set_yscale("log")
        ax.legend(fontsize="small")
        return ax

    def state(self, t: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """DOFs, velocities and accelerations, each shape (n,), at time t.

        Derivatives use the balance's ``frequencies`` (Newmark-warped when it was solved
        with a time step, so that the three are a state of that scheme's orbit).
        """
        X = self.coefficients
        q, v, a = X[0].copy(), np.zeros_like(X[0]), np.zeros_like(X[0])
        for h in range(1, self.harmonics + 1):
            c, s = np.cos(h * self.omega * t), np.sin(h * self.omega * t)
            w = self.frequencies[h - 1]
            q += X[2 * h - 1] * c + X[2 * h] * s
            v += w * (-X[2 * h - 1] * s + X[2 * h] * c)
            a -= w * w * (X[2 * h - 1] * c + X[2 * h] * s)
        return q, v, a

    def harmonic_amplitudes(self, point: float) -> np.ndarray:
        """Amplitudes of harmonics 0..H of w at ``point`` (m), shape (H + 1,)."""
        from ..mhb.output import harmonic_magnitudes

        return harmonic_magnitudes(self.model.interpolation([point]) @ self.coefficients.T)[0]

    def amplitude(self, point: float) -> float:
        """Amplitude of the fundamental of w at ``point``, m."""
        return float(self.harmonic_amplitudes(point)[1])


@keyword_arguments()
def harmonic_balance(model: FEModel, *, omega: float | None = None, frequency_hz: float | None = None,
                     voltage: float, harmonics: int = 3, samples: int | None = None, time_step: float | None = None,
                     start: FEHarmonicBalance | None = None, tol: float = 1e-10,
                     max_iterations: int = 20) -> FEHarmonicBalance:
    """Solve the harmonic balance of the FE model at one frequency and voltage.

    Parameters
    ----------
    model : FEModel
    omega : float, keyword
        Excitation circular frequency Omega, rad/s (> 0); or give ``frequency_hz``.
    frequency_hz : float, keyword
        Omega / 2 pi, Hz (instead of ``omega``).
    voltage : float, keyword
        U0, V.
    harmonics : int
        H, the highest harmonic kept.
    samples : int, optional
        Time samples per period for the AFT; default max(32, 8 H).
    time_step : float, optional
        Balance the Newmark scheme with this step instead of the continuous equations.
    start : FEHarmonicBalance, optional
        Initial guess (same H); otherwise the linear response.  When Newton fails from it
        the voltage is raised in smaller steps from the start's voltage (or from 0 V),
        within a budget of Newton iterations.

    Returns
    -------
    FEHarmonicBalance
        ``success`` is False when Newton's method did not converge.

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> m = FEModel.from_system(default_system())
    >>> hb = harmonic_balance(m, frequency_hz=15.4, voltage=50.0)  # doctest: +SKIP
    >>> hb.amplitude(0.37)                                   # doctest: +SKIP
    """
    omega = to_omega(omega, frequency_hz)
    if not omega > 0:
        raise PiezobeamError(f"the excitation frequency must be positive, got {omega!r} rad/s")
    samples = samples or max(32, 8 * harmonics)
    if samples <= 2 * harmonics:
        raise PiezobeamError(f"{samples} samples cannot resolve {harmonics} harmonics")
    balance = Balance(model, omega=omega, harmonics=harmonics, samples=samples, time_step=time_step)
    if start is not None and start.harmonics == harmonics and start.success:
        X, u = start.coefficients.copy(), start.voltage
    else:
        X, u = _linear_guess(model, balance, voltage), voltage
    X, u, ok, iterations = _continue(balance, X, u, voltage, tol, max_iterations)
    if not ok and u == voltage:
        X, u, ok, more = _continue(balance, np.zeros_like(X), 0.0, voltage, tol, max_iterations)
        iterations += more
    message = (f"converged in {iterations} Newton iterations" if ok
               else f"Newton's method did not converge beyond {u:.6g} V")
    return FEHarmonicBalance(X, omega, u, balance.frequencies, ok, message, iterations, model)


def _continue(balance, X, u, voltage, tol, max_iterations, budget: int = 150):
    """Newton at ``voltage`` from (X, u), halving the voltage step on failure.

    Gives up after ``budget`` Newton iterations in all.
    """
    step, total = voltage - u, 0
    while total < budget:
        remaining = voltage - u
        target = voltage if abs(step) >= abs(remaining) else u + step
        X_new, ok, iterations = balance.newton(X, voltage=target, tol=tol, max_iterations=max_iterations)
        total += iterations
        if ok:
            X, u = X_new, target
            if u == voltage:
                return X, u, True, total
            step *= 2.0
        else:
            if step == 0.0:
                return X, u, False, total
            step *= 0.5
            if abs(step) < 1e-4 * max(abs(voltage), 1.0):
                return X, u, False, total
    return X, u, False, total


def _linear_guess(model: FEModel, balance: Balance, voltage: float) -> np.ndarray:
    """The linear response (inertia and damping at the balance's first frequency)."""
    X = np.zeros((balance.m, model.n))
    Q = voltage * harmonic_response(model, omega=balance.frequencies[0])
    X[1], X[2] = Q.real, -Q.imag
    return X
