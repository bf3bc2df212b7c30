"""Curve kinds: what a kind of measured curve sweeps, and how the model predicts it.

A kind is a name in files and in ``Curve.kind``, looked up once in :data:`CURVE_KINDS`:
``amplitude`` (against voltage at a fixed frequency; the nearest stable steady state),
``backbone`` (the resonance peak against voltage, at the frequency of the peak; the peak a
slow sweep reaches, :func:`piezobeam.hb.path.reachable_peak`) and ``sweep`` (against
frequency at a fixed voltage).  Each is a :class:`CurveKind` of small functions: the steady
state ones for amplitude curves and sweeps, the peak ones for backbones.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import PiezobeamError
from ..hb.folds import fold_sensitivity, top_sensitivity
from ..hb.frf import has_nonlinear_damping
from ..hb.path import reachable_peak, reachable_peaks
from .forward import balance_function, nearest_branch, peak_function, root_sensitivity

__all__ = ["CurveKind", "CURVE_KINDS", "curve_kind"]

_VOLTAGE_LABEL = "voltage amplitude U0 (V)"
_FREQUENCY_LABEL = "frequency (Hz)"
_ALL = ("d", "c", "eps1", "g", "mu2", "mu3")


def steady_prediction(k, shape, curve, solver) -> np.ndarray:
    """The nearest stable steady state (m) of the balance ``solver(k, omega=, voltage=)``."""
    amp, stable = solver(k, omega=curve.omega, voltage=curve.voltage)
    return nearest_branch(shape[:, None] * amp, stable, curve.amplitude)


def steady_sensitivity(k, X, curve) -> np.ndarray:
    """dX/d(d, c, eps1, g, mu2, mu3) (n, 6) of steady states X = A^2 of the balance."""
    return root_sensitivity(balance_function, k, X, curve.omega, curve.voltage)


def steady_branches(k, shape: float, voltage, omega, solver):
    """Every branch (m) and its stability (n, B) at (U0, Omega), for drawing."""
    amp, stable = solver(k, omega=np.asarray(omega, float), voltage=np.asarray(voltage, float))
    return shape * amp, stable


def steady_record(k, voltage, frequency_hz, solver):
    """What the stepped experiment records (:mod:`.synth`): modal amplitudes and frequencies."""
    amp, stable = solver(k, omega=2 * np.pi * frequency_hz, voltage=voltage)
    return _follow(amp, stable, voltage), frequency_hz


def sweep_record(k, voltage, frequency_hz, solver):
    amp, stable = solver(k, omega=2 * np.pi * frequency_hz, voltage=voltage)
    return _follow(amp, stable, frequency_hz), frequency_hz


def _follow(amp, stable, swept) -> np.ndarray:
    """In increasing ``swept`` quantity, the stable steady state nearest the previous one."""
    out = np.full(swept.size, np.nan)
    previous = 0.0
    for i in np.argsort(swept, kind="stable"):
        ok = np.isfinite(amp[i]) & stable[i]
        ok = ok if ok.any() else np.isfinite(amp[i])
        if ok.any():
            candidates = np.where(ok, amp[i], np.nan)
            previous = out[i] = candidates[np.nanargmin(np.abs(candidates - previous))]
    return out


def peak_prediction(k, shape, curve, solver) -> np.ndarray:
    return shape * reachable_peak(k, curve.voltage)[0]


def peak_sensitivity(k, X, curve) -> np.ndarray:
    """dX/d(d, c, eps1, g, ...) of the reachable peak: of the peak quartic at a top, of the
    fold's two equations at a fold (:func:`piezobeam.hb.folds.fold_sensitivity`); with
    non-linear damping (the quartic assumes a constant d) both from their two equations."""
    out = root_sensitivity(peak_function, k, X, curve.omega, curve.voltage)
    A, omega, _, kind, _, _ = reachable_peaks(k, curve.voltage)
    voltage = np.asarray(curve.voltage, float)
    if not has_nonlinear_damping(k):
        for i in map(int, np.flatnonzero(kind == "fold")):
            out[i, :4] = fold_sensitivity(k, float(voltage[i]), A[i] ** 2, omega_squared=omega[i] ** 2)
        return out
    for i in range(out.shape[0]):
        if not (np.isfinite(A[i]) and A[i] > 0):
            out[i] = 0.0 if A[i] == 0 else np.nan
            continue
        sensitivity = fold_sensitivity if kind[i] == "fold" else top_sensitivity
        out[i] = sensitivity(k, float(voltage[i]), A[i] ** 2, omega_squared=omega[i] ** 2, names=_ALL)
    return out


def peak_branches(k, shape: float, voltage, omega, solver):
    a = shape * reachable_peak(k, voltage)[0]
    return a[:, None], np.isfinite(a)[:, None]


def peak_record(k, voltage, frequency_hz, solver):
    A, omega = reachable_peak(k, voltage)
    return A, np.where(np.isfinite(omega), omega / (2 * np.pi), frequency_hz)


@dataclass(frozen=True, repr=False)
class CurveKind:
    """One kind of curve: its functions (module docstring) and whether it sweeps the frequency."""

    name: str
    predict: Callable
    sensitivity: Callable
    branches: Callable
    record: Callable
    sweeps_frequency: bool = False

    def __repr__(self) -> str:
        return f"<curve kind {self.name!r}>"

    def __reduce__(self):
        return (curve_kind, (self.name,))  # a copy or pickle is the shared instance

    def abscissa(self, curve) -> tuple[np.ndarray, str]:
        """The swept quantity of ``curve`` and its axis label."""
        if self.sweeps_frequency:
            return curve.frequency_hz, _FREQUENCY_LABEL
        return curve.voltage, _VOLTAGE_LABEL

    def fixed(self, curve) -> str:
        """What is held fixed along ``curve``, e.g. ``" at 15.58 Hz"`` (empty for a backbone)."""
        if self.sweeps_frequency:
            return f" at {np.median(curve.voltage):.4g} V"
        return f" at {np.median(curve.frequency_hz):.5g} Hz" if self.name == "amplitude" else ""

    def label(self, curve) -> str:
        """A default label naming kind, mode and the fixed quantity, e.g. ``amplitude-mode1-15.42Hz``."""
        mode = f"-mode{curve.mode}" if curve.mode else ""
        fixed = {"amplitude": f"-{curve.frequency_hz[0]:.5g}Hz", "sweep": f"-{curve.voltage[0]:.4g}V"}
        return f"{self.name}{mode}{fixed.get(self.name, '')}"

    def grid(self, curve, points: int):
        """(abscissa, voltage, omega) of a fine grid over the range of ``curve``."""
        if self.sweeps_frequency:
            lo, hi = float(np.min(curve.frequency_hz)), float(np.max(curve.frequency_hz))
            f = np.linspace(max(lo - 0.05 * (hi - lo), 1e-6), hi + 0.05 * (hi - lo), points)
            return f, np.full(points, float(np.median(curve.voltage))), 2 * np.pi * f
        u = np.linspace(0.0, 1.05 * float(np.max(curve.voltage)), points)
        return u, u, np.full(points, 2 * np.pi * float(np.median(curve.frequency_hz)))

    def synthetic_points(self, voltages, frequency_hz):
        """(U, f) of the points of a synthetic curve, shape (n,) each (f of ones if not given)."""
        U = np.atleast_1d(np.asarray(voltages, float))
        f = None if frequency_hz is None else np.atleast_1d(np.asarray(frequency_hz, float))
        if self.sweeps_frequency:
            if f is None or U.size != 1:
                raise PiezobeamError("a sweep needs one voltage and an array of frequencies")
            return np.full(f.size, U[0]), f
        if f is not None and f.size not in (1, U.size):
            raise PiezobeamError("frequency_hz must be one value or one per voltage")
        if np.any(U < 0) or (f is not None and np.any(f <= 0)):
            raise PiezobeamError("voltages must not be negative and frequencies must be positive")
        return U, (np.broadcast_to(f, U.shape).copy() if f is not None else np.ones_like(U))


#: Kind name -> its shared CurveKind, in the order of ``KINDS``.
CURVE_KINDS: Mapping[str, CurveKind] = MappingProxyType({
    "amplitude": CurveKind("amplitude", steady_prediction, steady_sensitivity, steady_branches, steady_record),
    "backbone": CurveKind("backbone", peak_prediction, peak_sensitivity, peak_branches, peak_record),
    "sweep": CurveKind("sweep", steady_prediction, steady_sensitivity, steady_branches, sweep_record, True)})


def curve_kind(name: str) -> CurveKind | None:
    """The CurveKind of a kind name, None if there is no such kind."""
    return CURVE_KINDS.get(name) if isinstance(name, str) else None
