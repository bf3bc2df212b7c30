"""Time integration of any steady-state model: the independent check of the balance.

    M a + D v + K q + force(q, u(t), v, a) = 0,    u(t) = U cos(Omega t),

integrated as a first-order system in (q, v) with scipy's ``solve_ivp``.  The acceleration
is solved from the equation at every evaluation: a = -M^-1 (...) when the force does not
depend on a, by Newton on the acceleration (Jacobian M + d force / d a) when it does
(``rates == 2``).  The monodromy matrix comes from the variational equations

    d/dt [dq; dv] = [[0, I], [-(M + f_a)^-1 (K + f_q), -(M + f_a)^-1 (D + f_v)]] [dq; dv]

integrated along one period; its eigenvalues are the Floquet multipliers.

Sparse (FE) models are accepted: M is factorised once (sparse LU) and, with a-dependent
forces, M + f_a at each evaluation; but the explicit default integrator takes steps of the
order of the highest FE eigenperiod, so an FE run of many periods is slow (minutes), and
the monodromy matrix of an FE model is dense (2n x 2n) -- use it on reduced models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import scipy.sparse as sp
from scipy.integrate import solve_ivp
from scipy.sparse.linalg import splu

from .._frequency import keyword_arguments
from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from .fourier import period_phasors
from .model import is_sparse_model, linear_part, model_rates
from .output import harmonic_magnitudes

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .model import SteadyModel

__all__ = ["Simulation", "simulate", "monodromy", "periodic_orbit", "orbit_start"]

_NEWTON_STEPS = 30


def _dense_on_pattern(values, pattern, n):
    out = np.zeros((n, n))
    out[pattern[0], pattern[1]] = values
    return out


class _Dynamics:
    """The accelerations of a model and their derivatives at one instant."""

    def __init__(self, model, omega, voltage):
        self.model, self.omega, self.voltage = model, float(omega), float(voltage)
        self.n = int(model.n)
        self.rates = model_rates(model)
        self.sparse = is_sparse_model(model)
        self.M, self.D, self.K = linear_part(model)
        self.pattern = tuple(np.asarray(a, dtype=int) for a in model.pattern)
        self._mass_lu = splu(sp.csc_matrix(self.M)) if self.sparse else None
        self._mass_inv = None if self.sparse else np.linalg.inv(self.M)
        self.nfev = 0

    def _call(self, name, q, u, v, a):
        f = getattr(self.model, name)
        if self.rates == 0:
            return f(q[None, :], np.array([u]))
        return f(q[None, :], np.array([u]), v[None, :], None if self.rates < 2 else a[None, :])

    def _effective_mass(self, q, u, v, a):
        da = self.model.force_rate_jacobian(q[None, :], np.array([u]), v[None, :], a[None, :])[1][0]
        if self.sparse:
            return sp.csc_matrix(self.M + sp.csc_matrix((da, self.pattern), shape=(self.n, self.n)))
        return self.M + _dense_on_pattern(da, self.pattern, self.n)

    def _solve_mass(self, rhs, mass=None):
        if mass is None:
            return self._mass_lu.solve(rhs) if self.sparse else self._mass_inv @ rhs
        return splu(mass).solve(rhs) if self.sparse else np.linalg.solve(mass, rhs)

    def acceleration(self, t, q, v):
        """(a, u) at time t; Newton on a when the force depends on it."""
        u = self.voltage * math.cos(self.omega * t)
        linear = self.D @ v + self.K @ q
        a = np.zeros(self.n)
        a = self._solve_mass(-(linear + self._call("force", q, u, v, a)[0]))
        self.nfev += 1
        if self.rates < 2:
            return a, u
        scale = max(float(np.abs(a).max()), 1e-300)
        for _ in range(_NEWTON_STEPS):
            r = self.M @ a + linear + self._call("force", q, u, v, a)[0]
            step = self._solve_mass(-r, self._effective_mass(q, u, v, a))
            a = a + step
            self.nfev += 1
            if np.abs(step).max() <= 1e-14 * max(scale, float(np.abs(a).max())):
                return a, u
        raise PiezobeamError(f"simulate: Newton on the acceleration did not converge at t = {t:g} s "
                             f"(|step| = {np.abs(step).max():.3g})")

    def system_matrix(self, t, q, v, a, u):
        """d(q', v')/d(q, v), shape (2n, 2n) (dense)."""
        n = self.n
        jq = self._call("force_jacobian", q, u, v, a)[0]
        stiff = _dense(self.K) + _dense_on_pattern(jq, self.pattern, n)
        damp = _dense(self.D)
        mass = _dense(self.M)
        if self.rates:
            dv, da = self.model.force_rate_jacobian(q[None, :], np.array([u]), v[None, :],
                                                    None if self.rates < 2 else a[None, :])
            damp = damp + _dense_on_pattern(dv[0], self.pattern, n)
            if da is not None:
                mass = mass + _dense_on_pattern(da[0], self.pattern, n)
        out = np.zeros((2 * n, 2 * n))
        out[:n, n:] = np.eye(n)
        out[n:, :n] = -np.linalg.solve(mass, stiff)
        out[n:, n:] = -np.linalg.solve(mass, damp)
        return out


def _dense(m):
    return m.toarray() if sp.issparse(m) else np.asarray(m)


def _check(model, frequency_hz, voltage, periods):
    try:
        f, u, p = float(frequency_hz), float(voltage), int(periods)
    except (TypeError, ValueError):
        raise PiezobeamError("simulate: frequency_hz, voltage and periods must be numbers") from None
    if not (math.isfinite(f) and f > 0):
        raise PiezobeamError(f"frequency_hz: must be a positive number, got {frequency_hz!r}")
    if not math.isfinite(u):
        raise PiezobeamError(f"voltage: expected a finite number, got {voltage!r}")
    if p < 1 or p != periods:
        raise PiezobeamError(f"periods: expected a positive integer, got {periods!r}")
    return 2 * math.pi * f, u, p


def _initial(model, initial):
    n = int(model.n)
    if initial is None:
        return np.zeros(2 * n)
    y0 = np.asarray(initial, dtype=float).ravel()
    if y0.size != 2 * n or not np.all(np.isfinite(y0)):
        raise PiezobeamError(f"initial: expected 2 n = {2 * n} finite numbers (q(0) then q'(0))")
    return y0


def _integrate(dyn, y0, t_span, t_eval, variational, rtol, atol, method):
    n = dyn.n

    def rhs(t, y):
        q, v = y[:n], y[n: 2 * n]
        a, u = dyn.acceleration(t, q, v)
        if not variational:
            return np.concatenate([v, a])
        phi = y[2 * n:].reshape(2 * n, 2 * n)
        return np.concatenate([v, a, (dyn.system_matrix(t, q, v, a, u) @ phi).ravel()])

    if variational:
        y0 = np.concatenate([y0, np.eye(2 * n).ravel()])
    return solve_ivp(rhs, t_span, y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)


@keyword_arguments()
def orbit_start(coefficients: ArrayLike, *, omega: float) -> np.ndarray:
    """(q(0), q'(0)), shape (2n,), of the periodic state with harmonic coefficients (2H+1, n) at Omega (rad/s)."""
    c = np.asarray(coefficients, dtype=float)
    k = np.arange(1, (c.shape[0] - 1) // 2 + 1)
    return np.concatenate([c[0] + c[1::2].sum(axis=0), omega * (k[:, None] * c[2::2]).sum(axis=0)])


@dataclass(frozen=True, eq=False)
class Simulation(ResultMixin):
    """A time history of a model under u = U cos(Omega t), and its last period.

    Attributes
    ----------
    frequency_hz, voltage_v : float
        Excitation.
    periods : int
        Number of excitation periods integrated.
    time_s : ndarray, shape (periods * samples + 1,)
        Sample times, s (samples per period equidistant).
    q, v : ndarray, shape (T, n)
        Coordinates and velocities at those times.
    output_m : ndarray, shape (T,)
        ``model.output @ q``, m.
    coefficients : ndarray, shape (2H+1, n)
        Harmonic coefficients 0..H of q over the last period (FFT of its samples; the layout of
        :class:`~piezobeam.mhb.fourier.FourierBasis`).
    harmonics_m : ndarray, shape (H+1,)
        Magnitudes of harmonics 0..H of the output over the last period, m.
    monodromy : ndarray, shape (2n, 2n) or None
        State-transition matrix of (q, q') over the last period (``monodromy=True``).
    multipliers : ndarray, shape (2n,) or None
        Its eigenvalues (Floquet multipliers when the last period is periodic), by descending modulus.
    success : bool
    message : str
    nfev : int
        Force evaluations (also as ``counters``).
    status : piezobeam.results.Status
        SUCCESS, or DIVERGED when the integration failed (property).
    """

    frequency_hz: float
    voltage_v: float
    periods: int
    time_s: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    output_m: np.ndarray = field(repr=False)
    coefficients: np.ndarray = field(repr=False)
    harmonics_m: np.ndarray
    monodromy: np.ndarray | None = field(repr=False)
    multipliers: np.ndarray | None
    success: bool
    message: str
    nfev: int

    _counters: ClassVar[tuple[str, ...]] = ("nfev",)

    @property
    def status(self) -> Status:
        """SUCCESS, or DIVERGED when the integration failed (``message`` says how)."""
        return Status.of(self.success, Status.DIVERGED)

    @property
    def final_state(self) -> np.ndarray:
        """(q, q') at the last sample, shape (2n,)."""
        return np.concatenate([self.q[-1], self.v[-1]])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: excitation, harmonics of the last period, multipliers as [re, im] pairs,
        and the protocol's ``success``, ``status``, ``message`` and counters."""
        mult = None if self.multipliers is None else [[float(m.real), float(m.imag)] for m in self.multipliers]
        return json_value({"frequency_hz": self.frequency_hz, "voltage_v": self.voltage_v, "periods": self.periods,
                           "harmonics_m": [float(h) for h in self.harmonics_m], "multipliers": mult,
                           "success": self.success, "status": self.status.value, "message": self.message,
                           "nfev": self.nfev})

    def plot(self, ax: Any = None) -> Any:
        """The output against time; returns the Axes."""
        ax = new_axes(ax)
        ax.plot(self.time_s, self.output_m)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("output (m)")
        return ax


def _last_period_coefficients(q, samples, harmonics):
    F = period_phasors(q[-samples - 1: -1], axis=0)
    H = min(int(harmonics), samples // 2 - 1)
    c = np.zeros((2 * H + 1, q.shape[1]))
    c[0] = F[0].real
    c[1::2] = F[1: H + 1].real
    c[2::2] = -F[1: H + 1].imag
    return c


@keyword_arguments()
def simulate(model: SteadyModel, *, frequency_hz: float, voltage: float, periods: int,
             initial: ArrayLike | None = None, samples_per_period: int = 64, harmonics: int = 7,
             monodromy: bool = False, rtol: float = 1e-10, atol: float = 1e-13,
             method: str = "DOP853") -> Simulation:
    """Integrate ``model`` in time under u = U cos(Omega t).

    Parameters
    ----------
    model : SteadyModel
        Any model of the engine, rate terms included (``rates`` 1 or 2; the acceleration is
        then solved by Newton on M a + force(q, u, v, a) + D v + K q = 0).
    frequency_hz : float
        Excitation frequency Omega / 2 pi, Hz.
    voltage : float
        Voltage amplitude U, V.
    periods : int
        Excitation periods to integrate (from t = 0).
    initial : array_like, shape (2n,), optional
        (q(0), q'(0)); default rest.  :func:`orbit_start` gives it from a balance state.
    samples_per_period : int, default 64
        Equidistant output samples per period (also the FFT length of the last period).
    harmonics : int, default 7
        Harmonics 0..H reported for the last period.
    monodromy : bool
        Also integrate the variational equations over the last period (dense, 2n x 2n).
    rtol, atol : float
        Integrator tolerances (``atol`` in the units of q and q').
    method : str, default "DOP853"
        Any ``scipy.integrate.solve_ivp`` method.

    Returns
    -------
    Simulation

    Examples
    --------
    A linear oscillator q'' + 0.1 q' + q = U cos(t) settles to amplitude U / 0.1:

    >>> from piezobeam.mhb import PolynomialModel, simulate
    >>> lin = PolynomialModel([[1.0]], [[0.1]], [[1.0]], excitation=[(0, 1.0, [0])])
    >>> run = simulate(lin, frequency_hz=1 / (2 * 3.141592653589793), voltage=0.01, periods=200)
    >>> round(float(run.harmonics_m[1]), 4)
    0.1
    """
    omega, voltage, periods = _check(model, frequency_hz, voltage, periods)
    samples = int(samples_per_period)
    if samples < 2 * int(harmonics) + 2:
        raise PiezobeamError(f"samples_per_period: need at least 2 H + 2 = {2 * int(harmonics) + 2}, got {samples}")
    dyn = _Dynamics(model, omega, voltage)
    n, T = dyn.n, 2 * math.pi / omega
    y0 = _initial(model, initial)
    t_all = np.arange(periods * samples + 1) * (T / samples)
    success, message = True, "integrated"
    split = (periods - 1) * samples
    first = _integrate(dyn, y0, (0.0, t_all[split]), t_all[: split + 1], False,
                       rtol, atol, method) if periods > 1 else None
    if first is not None and not first.success:
        return _failed(model, frequency_hz, voltage, periods, first, dyn)
    start = y0 if first is None else first.y[:, -1]
    last = _integrate(dyn, start, (t_all[split], t_all[-1]), t_all[split:], monodromy, rtol, atol, method)
    if not last.success:
        success, message = False, f"integration failed in the last period: {last.message}"
    ys = [last.y[: 2 * n]] if first is None else [first.y[:, :-1], last.y[: 2 * n]]
    y = np.concatenate(ys, axis=1).T
    t = t_all[: y.shape[0]]
    q, v = y[:, :n], y[:, n:]
    out = q @ np.asarray(model.output, dtype=float)
    coef = _last_period_coefficients(q, samples, harmonics) if y.shape[0] == t_all.size else \
        np.full((2 * harmonics + 1, n), np.nan)
    mags = harmonic_magnitudes((coef @ np.asarray(model.output, dtype=float))[None, :])[0]
    mono = mult = None
    if monodromy and last.success:
        mono = last.y[2 * n:, -1].reshape(2 * n, 2 * n)
        mult = np.linalg.eigvals(mono)
        mult = mult[np.argsort(-np.abs(mult), kind="stable")]
    return Simulation(frequency_hz=float(frequency_hz), voltage_v=voltage, periods=periods, time_s=t, q=q, v=v,
                      output_m=out, coefficients=coef, harmonics_m=mags, monodromy=mono, multipliers=mult,
                      success=success, message=message, nfev=dyn.nfev)


def _failed(model, frequency_hz, voltage, periods, sol, dyn):
    n = int(model.n)
    y = sol.y.T
    return Simulation(frequency_hz=float(frequency_hz), voltage_v=voltage, periods=periods, time_s=sol.t,
                      q=y[:, :n], v=y[:, n:], output_m=y[:, :n] @ np.asarray(model.output, dtype=float),
                      coefficients=np.zeros((1, n)), harmonics_m=np.zeros(1), monodromy=None, multipliers=None,
                      success=False, message=f"integration failed: {sol.message}", nfev=dyn.nfev)


@keyword_arguments()
def monodromy(model: SteadyModel, *, frequency_hz: float, voltage: float, state: ArrayLike, rtol: float = 1e-12,
              atol: float = 1e-14, method: str = "DOP853"):
    """One period from ``state`` = (q(0), q'(0)) with the variational equations.

    Returns
    -------
    end : ndarray, shape (2n,)
        (q(T), q'(T)).
    matrix : ndarray, shape (2n, 2n)
        d end / d state, the monodromy matrix when ``state`` lies on a periodic orbit.
    """
    omega, voltage, _ = _check(model, frequency_hz, voltage, 1)
    dyn = _Dynamics(model, omega, voltage)
    n = dyn.n
    sol = _integrate(dyn, _initial(model, state), (0.0, 2 * math.pi / omega), None, True, rtol, atol, method)
    if not sol.success:
        raise PiezobeamError(f"monodromy: integration failed: {sol.message}")
    return sol.y[: 2 * n, -1], sol.y[2 * n:, -1].reshape(2 * n, 2 * n)


@keyword_arguments()
def periodic_orbit(model: SteadyModel, *, frequency_hz: float, voltage: float, state: ArrayLike,
                   tolerance: float = 1e-11, max_iterations: int = 15, rtol: float = 1e-12, atol: float = 1e-14,
                   method: str = "DOP853"):
    """The T-periodic orbit near ``state`` by Newton shooting, and its Floquet multipliers.

    Parameters
    ----------
    state : array_like, shape (2n,)
        Guess of (q(0), q'(0)), e.g. :func:`orbit_start` of a balance state.
    tolerance : float
        Convergence of the shooting step, relative to max(|state|, 1).

    Returns
    -------
    state : ndarray, shape (2n,)
        (q(0), q'(0)) of the orbit.
    multipliers : ndarray of complex, shape (2n,)
        Eigenvalues of its monodromy matrix, by descending modulus.

    Raises
    ------
    PiezobeamError
        When shooting does not converge.
    """
    y = np.asarray(state, dtype=float).copy()
    def period(state):
        return monodromy(model, frequency_hz=frequency_hz, voltage=voltage, state=state, rtol=rtol, atol=atol,
                         method=method)

    for _ in range(int(max_iterations)):
        end, matrix = period(y)
        step = np.linalg.solve(matrix - np.eye(y.size), y - end)
        y = y + step
        if np.abs(step).max() <= tolerance * max(1.0, float(np.abs(y).max())):
            _, matrix = period(y)
            mult = np.linalg.eigvals(matrix)
            return y, mult[np.argsort(-np.abs(mult), kind="stable")]
    raise PiezobeamError(f"periodic_orbit: shooting did not converge in {max_iterations} iterations "
                         f"(last step {np.abs(step).max():.3g})")
