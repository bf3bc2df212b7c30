"""What a slow frequency sweep reaches: the path of states, its jumps and its resonance peak.

A quasi-static sweep starts from rest at one end of the band, follows the stable steady
state it is on (single-harmonic balance, :func:`~piezobeam.hb.harmonic_balance`) until that
state ends at a fold (a vertical tangent of the response, :func:`~piezobeam.hb.frf.fold_points`),
jumps to where the slow flow takes the fold state (:func:`~piezobeam.hb.frf.jump_from_fold`)
and goes on from there.  Its resonance peak is the largest amplitude on that path: the top
of the response curve when the path passes over it, else the last stable state before a
fold.  A top of the curve that neither sweep passes (the top of a closed or crossing curve,
whose neighbourhood is unstable) is not a resonance anyone measures by sweeping; it is
reported separately as unreachable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._frequency import band_to_omega, keyword_arguments
from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value
from . import _plot
from .balance import phase_of
from .frf import _sides, fold_points, jump_from_fold, peak_amplitudes, search_range
from .peaks import reachable_peak, reachable_peaks  # noqa: F401 (re-exported: the fast peak)
from .slowflow import settle
from .steady import harmonic_balance

__all__ = ["SweepPath", "ResonancePeaks", "sweep_path", "resonance_peaks", "reachable_peak",
           "reachable_peaks"]

_FAR = 0.1  # a continuation step this large (relative) is checked by the slow flow


@dataclass(frozen=True, eq=False)
class SweepPath(ResultMixin):
    """The states a quasi-static sweep in one direction passes through.

    Attributes
    ----------
    direction : {'up', 'down'}
    voltage : float
        U0, V.
    omega : ndarray, shape (N,)
        The frequency grid in sweep order, rad/s.
    modal_amplitude, phase : ndarray, shape (N,)
        A (units of the modal coordinate p) and phi (rad) of the state followed at each grid point (NaN after a
        runaway).
    jumps : tuple of Jump
        The jumps met, in sweep order.
    peak_modal_amplitude, peak_omega : float
        The largest amplitude on the path and its Omega (rad/s).
    peak_kind : {'top', 'fold', 'grid', 'edge'}
        Where the peak lies: on the top of the curve, at a fold just before a jump, at a
        grid point or at the end of the band.
    success : bool
        False when the state ran away (no bounded state left).
    message : str
    slow_flow_runs : int
        Slow-flow integrations used (the start from rest, the jumps and checked steps).
    tops_passed : ndarray, shape (T,)
        Amplitudes of the tops of the curve the path passes over.
    """

    direction: str
    voltage: float
    omega: np.ndarray
    modal_amplitude: np.ndarray
    phase: np.ndarray
    jumps: tuple
    peak_modal_amplitude: float
    peak_omega: float
    peak_kind: str
    success: bool
    message: str
    slow_flow_runs: int
    tops_passed: np.ndarray = field(default_factory=lambda: np.zeros(0))

    _counters = ("slow_flow_runs",)

    @property
    def peak_frequency_hz(self) -> float:
        return self.peak_omega / (2 * np.pi)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NO_SOLUTION)

    def plot(self, ax=None):
        """A (units of p) of the followed state against frequency (Hz), with its jumps."""
        ax = _plot.axes(ax)
        f = self.omega / (2 * np.pi)
        ax.plot(f, self.modal_amplitude, "-", color="C0", label=f"sweep {self.direction}")
        for j in self.jumps:
            ax.annotate("", xy=(j.frequency_hz, j.to_m), xytext=(j.frequency_hz, j.from_m),
                        arrowprops=dict(arrowstyle="->", color="C3", lw=1))
        ax.set_xlabel("excitation frequency (Hz)")
        ax.set_ylabel("modal amplitude A")
        ax.legend(fontsize="small")
        return ax

    def to_dict(self) -> dict:
        return json_value({"status": self.status, "direction": self.direction, "voltage_V": self.voltage,
                "frequency_hz": (self.omega / (2 * np.pi)).tolist(), "amplitude": self.modal_amplitude.tolist(),
                "jumps": [{"frequency_hz": j.frequency_hz, "from": j.from_modal_amplitude, "to": j.to_modal_amplitude,
                           "direction": j.direction} for j in self.jumps],
                "peak_amplitude": self.peak_modal_amplitude, "peak_frequency_hz": self.peak_frequency_hz,
                "peak_kind": self.peak_kind, "success": self.success, "message": self.message,
                "slow_flow_runs": self.slow_flow_runs})


@dataclass(frozen=True, eq=False)
class ResonancePeaks(ResultMixin):
    """The resonance peak each sweep direction reaches, and the tops no sweep reaches.

    Attributes
    ----------
    up, down : SweepPath
    top_modal_amplitude, top_omega : ndarray, shape (T,)
        Every top (zero discriminant) of the response curve in the band.
    top_reachable : ndarray of bool, shape (T,)
        Whether a sweep passes over that top.
    """

    up: SweepPath
    down: SweepPath
    top_modal_amplitude: np.ndarray
    top_omega: np.ndarray
    top_reachable: np.ndarray

    @property
    def peak(self) -> SweepPath:
        """The sweep that reaches the larger amplitude (what one records sweeping both ways)."""
        return self.up if not self.down.peak_modal_amplitude > self.up.peak_modal_amplitude else self.down

    @property
    def peak_modal_amplitude(self) -> float:
        return self.peak.peak_modal_amplitude

    @property
    def peak_omega(self) -> float:
        return self.peak.peak_omega

    @property
    def unreachable_top(self) -> tuple[float, float]:
        """(A, Omega) of the largest top above both sweep peaks that no sweep reaches (NaNs if none)."""
        above = ~self.top_reachable & (self.top_modal_amplitude > self.peak_modal_amplitude)
        if not above.any():
            return float("nan"), float("nan")
        i = int(np.argmax(np.where(above, self.top_modal_amplitude, -np.inf)))
        return float(self.top_modal_amplitude[i]), float(self.top_omega[i])

    @property
    def success(self) -> bool:
        return self.up.success and self.down.success

    @property
    def message(self) -> str:
        return f"up: {self.up.message}; down: {self.down.message}"

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NO_SOLUTION)

    @property
    def counters(self) -> dict[str, int]:
        return {"slow_flow_runs": self.up.slow_flow_runs + self.down.slow_flow_runs}

    def plot(self, ax=None):
        """Both sweeps' paths on one axis (:meth:`SweepPath.plot`)."""
        ax = self.up.plot(ax)
        return self.down.plot(ax)

    def to_dict(self) -> dict:
        a, w = self.unreachable_top
        return json_value({"status": self.status, **self.counters, "up": self.up.to_dict(),
                "down": self.down.to_dict(), "peak_sweep": self.peak.direction,
                "peak_amplitude": self.peak_modal_amplitude, "peak_frequency_hz": self.peak_omega / (2 * np.pi),
                "top_amplitude": self.top_modal_amplitude.tolist(),
                "top_frequency_hz": (self.top_omega / (2 * np.pi)).tolist(),
                "top_reachable": self.top_reachable.tolist(), "unreachable_top_amplitude": a,
                "unreachable_top_frequency_hz": w / (2 * np.pi), "success": self.success, "message": self.message})


def _tops(osc, voltage, *, omega_band, x_range):
    """(A, Omega, phi) of each top of the response curve with Omega in ``omega_band`` (rad/s)."""
    band = omega_band
    A = peak_amplitudes(osc, voltage, x_range)
    w = np.array([np.nanmean(_sides(osc, voltage, a * a)) if np.isfinite(_sides(osc, voltage, a * a)).any()
                  else np.nan for a in A])
    omega = np.sqrt(w)
    inside = np.isfinite(omega) & (omega >= band[0]) & (omega <= band[1])
    A, omega = A[inside], omega[inside]
    return A, omega, phase_of(osc, omega=omega, voltage=voltage, amplitude=A)


def _phasors(states):
    z = states.modal_amplitude * np.exp(1j * np.nan_to_num(states.phase))
    return np.where(np.isfinite(states.modal_amplitude), z, np.nan)


def _nearest(candidates, z):
    """Index of the finite candidate nearest z, or -1."""
    d = np.abs(candidates - z)
    return int(np.nanargmin(d)) if np.isfinite(d).any() else -1


class _Walker:
    """The grid walk of :func:`sweep_path` (one direction)."""

    def __init__(self, osc, voltage, *, omega_grid, direction, folds, tops):
        self.osc, self.voltage, self.grid, self.direction = osc, voltage, omega_grid, direction
        states = harmonic_balance(osc, omega=omega_grid, voltage=voltage)
        self.z = _phasors(states)
        self.stable = states.stable
        self.folds = [f for f in folds if f.sweep == direction]
        self.tops = tops
        self.runs = 0
        self.jumps = []
        self.candidates = []  # (A, Omega, kind)

    def _settle(self, z, *, omega):
        self.runs += 1
        return settle(self.osc, omega=float(omega), voltage=self.voltage, start=complex(z))

    def start(self):
        end = self._settle(0.0, omega=self.grid[0])
        if not end.success:
            return None
        return self.z[0][_nearest(np.where(self.stable[0], self.z[0], np.nan), end.phasor)]

    def _fold_between(self, i, z):
        """The fold of the followed branch between grid points i and i + 1, or None."""
        lo, hi = sorted((self.grid[i], self.grid[i + 1]))
        stable_here = np.where(self.stable[i], self.z[i], np.nan)
        for jump in self.folds:
            if lo < jump.omega <= hi or (jump.omega == lo and self.direction == "down"):
                zf = jump.from_modal_amplitude * np.exp(1j * jump.from_phase)
                k = _nearest(stable_here, zf)
                if k >= 0 and abs(stable_here[k] - z) <= 1e-12 * abs(z) + 1e-300:
                    return jump
        return None

    def step(self, i, z):
        """The state at grid point i + 1 continued from z at grid point i (None: runaway)."""
        jump = self._fold_between(i, z)
        if jump is not None:
            self.jumps.append(jump)
            self.candidates.append((jump.from_modal_amplitude, jump.omega, "fold"))
            if not np.isfinite(jump.to_modal_amplitude):
                return None
            z = jump.to_modal_amplitude * np.exp(1j * jump.to_phase)
        stable_next = np.where(self.stable[i + 1], self.z[i + 1], np.nan)
        k = _nearest(stable_next, z)
        if k < 0:
            return None
        new = stable_next[k]
        if abs(new - z) > _FAR * max(abs(z), abs(new)):
            end = self._settle(z, omega=self.grid[i + 1])
            if not end.success:
                return None
            new = stable_next[_nearest(stable_next, end.phasor)]
        return new

    def tops_passed(self, path):
        """Tops of the curve the path passes over: both neighbouring path states are the
        states nearest the top."""
        passed = []
        for a, omega, phi in zip(*self.tops):
            zt = a * np.exp(1j * phi)
            i = np.searchsorted(np.sort(self.grid), omega) - 1
            if self.direction == "down":
                i = self.grid.size - 2 - i
            if not 0 <= i < self.grid.size - 1 or not np.isfinite(path[i:i + 2]).all():
                continue
            near = all(_nearest(self.z[j], zt) == _nearest(self.z[j], path[j]) for j in (i, i + 1))
            if near and abs(path[i] - zt) <= 2 * _FAR * abs(zt):
                passed.append((a, omega))
        return passed


@keyword_arguments()
def sweep_path(osc, *, omega_band=None, band_hz=None, voltage, direction, points=400,
               folds=None, tops=None) -> SweepPath:
    """The states a quasi-static sweep passes through, its jumps and its resonance peak.

    Parameters
    ----------
    osc : SingleModeOscillator
        Needs damping d > 0.
    omega_band : (float, float), keyword
        Omega range, rad/s; the sweep starts from rest at one end.
    band_hz : (float, float), keyword
        The same in Hz (instead of ``omega_band``).
    voltage : float, keyword
        U0, V.
    direction : {'up', 'down'}
    points : int, default 400
        Frequency grid on which the followed state is tracked (the folds and tops are
        located exactly, whatever the grid).
    folds, tops
        Precomputed jumps (:func:`~piezobeam.hb.frf.jump_points`) and tops; for
        :func:`resonance_peaks`, which shares them between both directions.

    Returns
    -------
    SweepPath

    Examples
    --------
    A softening Duffing oscillator: sweeping down follows the upper branch to its fold.

    >>> from piezobeam.hb import SingleModeOscillator
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)
    >>> p = sweep_path(osc, omega_band=(0.8, 1.1), voltage=0.02, direction="down")
    >>> p.jumps[0].direction, bool(p.peak_omega < 1.0)
    ('down', True)
    """
    if direction not in ("up", "down"):
        raise PiezobeamError(f"direction must be 'up' or 'down', got {direction!r}")
    omega_band = band_to_omega(omega_band, band_hz)
    band = (float(min(omega_band)), float(max(omega_band)))
    if not 0 < band[0] < band[1]:
        raise PiezobeamError(f"omega_band must be two different positive frequencies, got {omega_band!r}")
    voltage = float(voltage)
    grid = np.linspace(band[0], band[1], int(points))
    if direction == "down":
        grid = grid[::-1]
    if folds is None or tops is None:
        folds, tops = _curve_features(osc, voltage, omega_band=band, points=points)
    walker = _Walker(osc, voltage, omega_grid=grid, direction=direction, folds=folds, tops=tops)
    path = np.full(grid.size, np.nan, complex)
    z = walker.start()
    message = f"sweep {direction} followed the band"
    if z is None:
        message = "the state runs away at the start of the band"
    else:
        path[0] = z
        for i in range(grid.size - 1):
            z = walker.step(i, z)
            if z is None:
                message = f"the state runs away at {grid[i + 1] / (2 * np.pi):.6g} Hz (no bounded state)"
                break
            path[i + 1] = z
    return _finish(walker, path, message)


def _finish(walker, path, message) -> SweepPath:
    grid = walker.grid
    amp = np.abs(path)
    ok = np.isfinite(amp)
    passed = walker.tops_passed(path)
    candidates = list(walker.candidates) + [(a, w, "top") for a, w in passed]
    if ok.any():
        i = int(np.nanargmax(amp))
        edge = i in (0, grid.size - 1)
        candidates.append((float(amp[i]), float(grid[i]), "edge" if edge else "grid"))
    best = max(candidates, key=lambda c: c[0], default=(np.nan, np.nan, "edge"))
    # a grid maximum is only an approximation of the top or fold it sits beside
    phase = np.angle(path)
    for arr in (grid, amp, phase):
        arr.setflags(write=False)
    return SweepPath(direction=walker.direction, voltage=walker.voltage, omega=grid, modal_amplitude=amp,
                     phase=phase, jumps=tuple(walker.jumps), peak_modal_amplitude=float(best[0]),
                     peak_omega=float(best[1]), peak_kind=best[2], success=bool(ok.all()),
                     message=message, slow_flow_runs=walker.runs,
                     tops_passed=np.array([a for a, _ in passed], float))


def _curve_features(osc, voltage, *, omega_band, points):
    """Jumps and tops of the response curve over ``omega_band`` (rad/s)."""
    band = omega_band
    states = harmonic_balance(osc, omega=np.linspace(band[0], band[1], int(points)), voltage=voltage)
    A = states.modal_amplitude[np.isfinite(states.modal_amplitude) & (states.modal_amplitude > 0)]
    if A.size == 0:
        return [], (np.zeros(0), np.zeros(0), np.zeros(0))
    x_range = search_range(osc, voltage, omega_band=band, amplitudes=A)
    folds = [jump_from_fold(osc, voltage, omega=float(w), amplitude=float(a), phase=float(p), keep_runaway=True)
             for w, a, p in zip(*fold_points(osc, voltage, omega_band=band, x_range=x_range))]
    return folds, _tops(osc, voltage, omega_band=band, x_range=x_range)


@keyword_arguments()
def resonance_peaks(osc, *, omega_band=None, band_hz=None, voltage, points=400) -> ResonancePeaks:
    """The resonance peak of a slow sweep up and of a slow sweep down, and the unreachable tops.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega_band : (float, float), keyword
        Omega range, rad/s (each sweep starts from rest at one end).
    band_hz : (float, float), keyword
        The same in Hz (instead of ``omega_band``).
    voltage : float, keyword
        U0, V.
    points : int, default 400

    Returns
    -------
    ResonancePeaks

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)
    >>> r = resonance_peaks(osc, omega_band=(0.8, 1.1), voltage=0.02)
    >>> r.peak.direction, bool(r.top_reachable.all())
    ('down', True)
    """
    omega_band = band_to_omega(omega_band, band_hz)
    band = (float(min(omega_band)), float(max(omega_band)))
    folds, tops = _curve_features(osc, float(voltage), omega_band=band, points=points)
    paths = {d: sweep_path(osc, voltage=voltage, omega_band=band, direction=d, points=points, folds=folds, tops=tops)
             for d in ("up", "down")}
    reached = np.array([any(np.any(p.tops_passed == a) for p in paths.values()) for a in tops[0]], bool)
    top_a, top_w = np.array(tops[0], float), np.array(tops[1], float)
    for arr in (reached, top_a, top_w):
        arr.setflags(write=False)
    return ResonancePeaks(up=paths["up"], down=paths["down"], top_modal_amplitude=top_a, top_omega=top_w,
                          top_reachable=reached)
