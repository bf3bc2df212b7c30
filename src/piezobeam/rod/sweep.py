"""Non-linear sweeps of the rod: the steady-state engine on the Ritz model, and time integration.

:func:`sweep` continues the periodic steady states of :class:`~piezobeam.rod.RodRitz` through a
band with :func:`piezobeam.mhb.frequency_response` (multi-harmonic balance, Hill stability,
folds located), and reads off what a slow sweep does: the sweep up follows the stable branch
from the low end to the fold at the highest frequency and jumps there, the sweep down follows
it from the high end to the fold at the lowest frequency.  Every state carries the fundamental
of the electric current, I = dQ/dt, what an experimenter on a rod measures.

:func:`integrate` runs the same equations in time (scipy's DOP853) for an independent check.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError, SolverError
from ..mhb import frequency_response
from ..mhb.result import SteadyPath
from ..results import ResultMixin, Status, json_value, new_axes
from .ritz import rod_ritz

__all__ = ["RodSweep", "sweep", "current_fundamental", "integrate", "TimeRun"]


def current_fundamental(model, coefficients, frequency_hz, voltage_v, samples=64):
    """|I_1|, A: harmonic 1 of the current of states given by harmonic coefficients.

    Parameters
    ----------
    model : RodRitz
    coefficients : ndarray, shape (P, 2H+1, n)
    frequency_hz, voltage_v : ndarray, shape (P,)
    """
    coefficients = np.asarray(coefficients, dtype=float)
    P, rows, n = coefficients.shape
    H = (rows - 1) // 2
    tau = 2 * np.pi * np.arange(samples) / samples
    k = np.arange(1, H + 1)
    synth = np.ones((samples, rows))
    synth[:, 1::2] = np.cos(np.outer(tau, k))
    synth[:, 2::2] = np.sin(np.outer(tau, k))
    q = np.einsum("jr,prn->pjn", synth, coefficients).reshape(-1, n)
    u = (np.asarray(voltage_v, dtype=float)[:, None] * np.cos(tau)[None]).ravel()
    Q = model.charge(q, u).reshape(P, samples)
    q1 = 2.0 / samples * (Q @ np.exp(-1j * tau))
    return 2 * np.pi * np.asarray(frequency_hz, dtype=float) * np.abs(q1)


@dataclass(frozen=True, eq=False)
class RodSweep(ResultMixin):
    """A rod's non-linear frequency response and the jumps of slow sweeps.

    Attributes
    ----------
    path : SteadyPath
        The continued path (all branches met, with stability and folds).
    current_a : ndarray, shape (P,)
        Fundamental of the current at every path point, A.
    up_index, down_index : ndarray of int
        Path points visited by the sweep up (in increasing frequency) and down.
    jump_up_hz, jump_down_hz : float
        Where the sweep up and the sweep down jump (NaN when there is no fold).
    voltage_v : float
    success : bool
        The path ended where it should and has no fold or two (one S of the response in the band).
    message : str
    status : piezobeam.results.Status
        The path's status when it failed (property); NOT_CONVERGED when it completed with a
        number of folds that a sweep up and down cannot be read from (the band cuts the S).
    counters : dict
        The path's: ``nfev``, ``njev``, ``steps``, ``rejected``.
    """

    path: SteadyPath
    current_a: np.ndarray
    up_index: np.ndarray
    down_index: np.ndarray
    jump_up_hz: float
    jump_down_hz: float
    voltage_v: float
    success: bool
    message: str

    @property
    def status(self) -> Status:
        if self.path.status is not Status.SUCCESS:
            return self.path.status
        return Status.of(self.success, Status.NOT_CONVERGED)

    @property
    def counters(self) -> dict[str, int]:
        """The continuation's evaluation counts."""
        return self.path.counters

    @property
    def folds(self):
        return [b for b in self.path.bifurcations if b.kind == "fold"]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (docs/rod.md, ``rod sweep --json``)."""
        p = self.path

        def curve(idx):
            return {"frequency_hz": p.frequency_hz[idx].tolist(), "amplitude_m": p.amplitude_m[idx].tolist(),
                    "current_a": self.current_a[idx].tolist()}

        return {"voltage_v": self.voltage_v, "jump_up_hz": _num(self.jump_up_hz),
                "jump_down_hz": _num(self.jump_down_hz), "sweep_up": curve(self.up_index),
                "sweep_down": curve(self.down_index),
                "peak_strain": float(np.nanmax(p.peak_strain)),
                "folds": [{"frequency_hz": b.frequency_hz, "amplitude_m": b.amplitude_m} for b in self.folds],
                **json_value({**self._core(), **self.counters})}

    def plot(self, ax: Any = None, quantity: str = "amplitude") -> Any:
        """Sweep up (solid) and down (dashed), ``quantity`` ``"amplitude"`` (um) or ``"current"``
        (mA); returns the Axes."""
        if quantity not in ("amplitude", "current"):
            raise ParameterError("quantity", f"expected 'amplitude' or 'current', got {quantity!r}")
        ax = new_axes(ax)
        y = self.path.amplitude_m * 1e6 if quantity == "amplitude" else self.current_a * 1e3
        f = self.path.frequency_hz / 1e3
        ax.plot(f[self.up_index], y[self.up_index], "-", label="sweep up")
        ax.plot(f[self.down_index], y[self.down_index], "--", label="sweep down")
        ax.set_xlabel("frequency (kHz)")
        ax.set_ylabel("amplitude (um)" if quantity == "amplitude" else "current (mA)")
        ax.legend()
        return ax


def _num(x):
    return None if not np.isfinite(x) else float(x)


def _sweeps(path):
    """Indices of the sweep up and down, and the jump frequencies, from a path and its folds."""
    f = path.frequency_hz
    folds = sorted((b for b in path.bifurcations if b.kind == "fold"), key=lambda b: b.index)
    order = np.arange(len(f))
    if len(folds) < 2:
        idx = order[np.argsort(f, kind="stable")]
        return idx, idx[::-1], np.nan, np.nan
    first, last = folds[0], folds[-1]
    f_up, f_down = first.frequency_hz, last.frequency_hz
    start, end = order[: first.index + 1], order[last.index + 1:]
    up = np.concatenate([start, end[f[end] > f_up]])
    down = np.concatenate([end[::-1], start[f[start] < f_down][::-1]])
    return up, down, f_up, f_down


def sweep(rod, *, voltage, band_hz, modes=3, harmonics=5, model=None, **options) -> RodSweep:
    """Frequency response of ``rod`` at ``voltage`` through ``band_hz``, with the sweep jumps.

    Parameters
    ----------
    rod : Rod
    voltage : float
        Voltage amplitude U, V.
    band_hz : (float, float)
        Frequency band, Hz.
    modes : int
        Ritz modes (ignored when ``model`` is given).
    harmonics : int or "auto"
        Harmonics of the balance.
    model : RodRitz, optional
    **options
        Passed to :func:`piezobeam.mhb.frequency_response`.

    Returns
    -------
    RodSweep
    """
    model = model or rod_ritz(rod, n=modes)
    path = frequency_response(model, voltage=voltage, band_hz=band_hz, harmonics=harmonics, **options)
    current = current_fundamental(model, path.coefficients, path.frequency_hz, path.voltage_v)
    up, down, f_up, f_down = _sweeps(path)
    n_folds = sum(b.kind == "fold" for b in path.bifurcations)
    message = path.message + (f"; sweep up jumps at {f_up:.2f} Hz, sweep down at {f_down:.2f} Hz"
                              if np.isfinite(f_up) else "; no jump")
    if n_folds not in (0, 2):
        message += f"; {n_folds} folds in the band (a sweep up and down is read from 0 or 2)"
    return RodSweep(path=path, current_a=current, up_index=up, down_index=down,
                    jump_up_hz=float(f_up), jump_down_hz=float(f_down), voltage_v=float(voltage),
                    success=bool(path.success and n_folds in (0, 2)), message=message)


@dataclass(frozen=True, eq=False)
class TimeRun:
    """End of a time integration at one frequency.

    Attributes
    ----------
    amplitude_m : float
        Harmonic 1 of the output over the last period, m.
    state : ndarray, shape (2n,)
        (q, q') at the end, to continue a stepped sweep.
    success : bool
    message : str
    nfev : int
    """

    amplitude_m: float
    state: np.ndarray
    success: bool
    message: str
    nfev: int


def integrate(model, *, frequency_hz, voltage, state=None, periods=200, rtol=1e-8, samples=64) -> TimeRun:
    """Integrate q'' + D q' + K q + force(q, U cos(2 pi f t)) = 0 over ``periods`` periods.

    Parameters
    ----------
    model : RodRitz (any SteadyModel with M = I)
    frequency_hz : float
    voltage : float
    state : ndarray, shape (2n,), optional
        Start (q, q'); rest by default.
    periods : int
    rtol : float
        Relative tolerance of DOP853 (absolute: rtol times the static modal response).

    Returns
    -------
    TimeRun
    """
    n = model.n
    omega = 2 * np.pi * frequency_hz
    K, D = np.asarray(model.stiffness), np.asarray(model.damping)

    def rhs(t, y):
        q, v = y[:n], y[n:]
        u = voltage * np.cos(omega * t)
        f = (model.force(q[None], np.array([u]), v[None]) if getattr(model, "rates", 0)
             else model.force(q[None], np.array([u])))[0]
        return np.concatenate([v, -(D @ v) - K @ q - f])

    y0 = np.zeros(2 * n) if state is None else np.asarray(state, dtype=float)
    T = 2 * np.pi / omega
    forcing = getattr(model, "conservative_force", model.force)(np.zeros((1, n)), np.array([1.0]))
    scale = abs(voltage) * np.max(np.abs(forcing)) / np.min(np.diag(K))
    atol = rtol * max(scale, 1e-30)
    t_last = np.linspace((periods - 1) * T, periods * T, samples + 1)[:-1]
    sol = solve_ivp(rhs, (0.0, periods * T), y0, method="DOP853", rtol=rtol,
                    atol=np.concatenate([np.full(n, atol), np.full(n, atol * omega)]), t_eval=t_last)
    if not sol.success:
        raise SolverError(f"rod time integration at {frequency_hz} Hz: {sol.message}")
    x = model.output @ sol.y[:n]
    tau = omega * t_last
    a1 = 2.0 / samples * abs(np.sum(x * np.exp(-1j * tau)))
    end = solve_ivp(rhs, (t_last[-1], periods * T), sol.y[:, -1], method="DOP853", rtol=rtol,
                    atol=np.concatenate([np.full(n, atol), np.full(n, atol * omega)])).y[:, -1]
    return TimeRun(amplitude_m=float(a1), state=end, success=True, message=sol.message, nfev=int(sol.nfev))
