"""Curve kinds: what a kind of measured curve sweeps, and how the model predicts it.

A curve's kind is a name in files and in :attr:`Curve.kind <piezobeam.identify.data.Curve>`
(``amplitude``, ``backbone``, ``sweep``).  The name is looked up once in :data:`CURVE_KINDS`
when the curve is made; everything that depends on the kind (the swept quantity, the grid
of the model drawn against it, the prediction at the measured points, its sensitivity,
the synthetic experiment) is a method of the :class:`CurveKind` found there.

- ``amplitude``: amplitude against voltage at a fixed frequency, predicted by the nearest
  stable steady state of the harmonic balance;
- ``backbone``: the peak amplitude of the resonance against voltage (the frequency column
  holds the frequency of the peak), predicted by the peak a slow sweep reaches (the top of
  the frequency response, or the last stable state before a fold where the top cannot be
  reached);
- ``sweep``: amplitude against frequency at a fixed voltage, like ``amplitude``.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from ..errors import PiezobeamError
from ..hb.folds import fold_sensitivity, top_sensitivity
from ..hb.frf import has_nonlinear_damping
from ..hb.path import reachable_peak, reachable_peaks
from .forward import balance_function, nearest_branch, peak_function, root_sensitivity

__all__ = ["CurveKind", "AmplitudeKind", "BackboneKind", "SweepKind", "CURVE_KINDS", "curve_kind"]

_VOLTAGE_LABEL = "voltage amplitude U0 (V)"
_FREQUENCY_LABEL = "frequency (Hz)"


class CurveKind:
    """The behaviour of one kind of curve (module docstring); one shared instance per kind.

    Attributes
    ----------
    name : str
        As in files and in ``Curve.kind``.
    equation : callable
        The equation the squared amplitude X = A^2 of a prediction solves,
        ``equation(X, c, d, eps1, g, m, f, omega, voltage) = 0``
        (:func:`~piezobeam.identify.forward.balance_function` or
        :func:`~piezobeam.identify.forward.peak_function`).
    """

    name: str = ""
    equation: Callable = staticmethod(balance_function)

    def __repr__(self) -> str:
        return f"<curve kind {self.name!r}>"

    def __reduce__(self):
        return (_named, (self.name,))  # a copy or pickle is the shared instance

    # -- the measured curve ---------------------------------------------------------------

    def swept(self, voltage, frequency_hz) -> np.ndarray:
        """The swept quantity of points with the given voltages (V) and frequencies (Hz)."""
        return np.asarray(voltage)

    def abscissa(self, curve) -> tuple[np.ndarray, str]:
        """The swept quantity of ``curve`` and its axis label."""
        return self.swept(curve.voltage, curve.frequency_hz), _VOLTAGE_LABEL

    def fixed(self, curve) -> str:
        """What is held fixed along ``curve``, e.g. ``" at 15.58 Hz"`` (empty if nothing)."""
        return ""

    def label(self, curve) -> str:
        """A default label naming kind, mode and the fixed quantity, e.g. ``amplitude-mode1-15.42Hz``."""
        mode = f"-mode{curve.mode}" if curve.mode else ""
        return f"{self.name}{mode}{self._label_suffix(curve)}"

    def _label_suffix(self, curve) -> str:
        return ""

    # -- the model ------------------------------------------------------------------------

    def predict(self, k, shape, curve, solver) -> np.ndarray:
        """Model amplitude (m) at the points of ``curve``, shape (n,).

        Parameters
        ----------
        k : SingleModeOscillator
            Coefficients of the curve's mode.
        shape : ndarray, shape (n,)
            |Phi_k(x)| at the points.
        curve : Curve
        solver : callable
            ``solver(k, omega, voltage) -> (amplitude (n, B), stable (n, B))``.
        """
        amp, stable = solver(k, curve.omega, curve.voltage)
        return nearest_branch(shape[:, None] * amp, stable, curve.amplitude)

    def sensitivity(self, k, X, curve) -> np.ndarray:
        """dX/d(d, c, eps1, g) of the squared modal amplitudes X of a prediction, shape (n, 4)."""
        return root_sensitivity(self.equation, k, X, curve.omega, curve.voltage)

    def branches(self, k, shape: float, voltage, omega, solver):
        """Every branch (m) and its stability at the given (U0, Omega), for drawing.

        Returns
        -------
        amplitude : ndarray, shape (n, B)
        stable : ndarray of bool, shape (n, B)
        """
        amp, stable = solver(k, np.asarray(omega, float), np.asarray(voltage, float))
        return shape * amp, stable

    def grid(self, curve, points: int):
        """(abscissa, voltage, omega) of a fine grid over the range of ``curve``."""
        u = np.linspace(0.0, 1.05 * float(np.max(curve.voltage)), points)
        return u, u, np.full(points, 2 * np.pi * float(np.median(curve.frequency_hz)))

    # -- the synthetic experiment ---------------------------------------------------------

    def synthetic_points(self, voltages, frequency_hz):
        """(U, f) of the points of a synthetic curve, shape (n,) each (f of ones if not given).

        Raises
        ------
        PiezobeamError
        """
        U = np.atleast_1d(np.asarray(voltages, float))
        f = None if frequency_hz is None else np.atleast_1d(np.asarray(frequency_hz, float))
        if f is not None and f.size not in (1, U.size):
            raise PiezobeamError("frequency_hz must be one value or one per voltage")
        if np.any(U < 0) or (f is not None and np.any(f <= 0)):
            raise PiezobeamError("voltages must not be negative and frequencies must be positive")
        return U, (np.broadcast_to(f, U.shape).copy() if f is not None else np.ones_like(U))

    def record(self, k, voltage, frequency_hz, solver):
        """What the experiment records (module docstring of :mod:`.synth`), modal amplitude.

        In increasing swept quantity, the stable steady state nearest the previous one.

        Returns
        -------
        amplitude : ndarray, shape (n,)
            Units of p (times |Phi_k(x)| gives metres).
        frequency_hz : ndarray, shape (n,)
            The frequencies of the points.
        """
        amp, stable = solver(k, 2 * np.pi * frequency_hz, voltage)
        return _follow(amp, stable, self.swept(voltage, frequency_hz)), frequency_hz


class AmplitudeKind(CurveKind):
    """Amplitude against voltage at a fixed frequency."""

    name = "amplitude"

    def fixed(self, curve) -> str:
        return f" at {np.median(curve.frequency_hz):.5g} Hz"

    def _label_suffix(self, curve) -> str:
        return f"-{curve.frequency_hz[0]:.5g}Hz"


class BackboneKind(CurveKind):
    """The resonance peak against voltage, at the frequency of the peak.

    The peak is what a slow sweep reaches (:func:`piezobeam.hb.path.reachable_peak`): the
    top of the response curve when a sweep passes over it, else the last stable state
    before the fold where the sweep jumps.  The top of a closed or crossing curve that no
    sweep reaches is not what a measured backbone records.
    """

    name = "backbone"
    equation = staticmethod(peak_function)

    def predict(self, k, shape, curve, solver) -> np.ndarray:
        return shape * reachable_peak(k, curve.voltage)[0]

    def sensitivity(self, k, X, curve) -> np.ndarray:
        """dX/d(d, c, eps1, g) of the reachable peak.

        At a top, implicit differentiation of the peak quartic (:func:`root_sensitivity`);
        at a fold, of the fold's two equations (:func:`piezobeam.hb.frf.fold_sensitivity`).
        """
        out = root_sensitivity(self.equation, k, X, curve.omega, curve.voltage)
        A, omega, _, kind, _, _ = reachable_peaks(k, curve.voltage)
        if has_nonlinear_damping(k):
            # the top quartic assumes a constant d: both kinds from their two equations
            for i in range(out.shape[0]):
                if not (np.isfinite(A[i]) and A[i] > 0):
                    out[i] = 0.0 if A[i] == 0 else np.nan
                    continue
                sensitivity = fold_sensitivity if kind[i] == "fold" else top_sensitivity
                out[i] = sensitivity(k, float(np.asarray(curve.voltage)[i]), A[i] ** 2, omega_squared=omega[i] ** 2,
                                     names=("d", "c", "eps1", "g", "mu2", "mu3"))
            return out
        for i in np.flatnonzero(kind == "fold"):
            out[i, :4] = fold_sensitivity(k, float(np.asarray(curve.voltage)[i]), A[i] ** 2,
                                          omega_squared=omega[i] ** 2)
        return out

    def branches(self, k, shape: float, voltage, omega, solver):
        a = shape * reachable_peak(k, voltage)[0]
        return a[:, None], np.isfinite(a)[:, None]

    def record(self, k, voltage, frequency_hz, solver):
        A, omega = reachable_peak(k, voltage)
        return A, np.where(np.isfinite(omega), omega / (2 * np.pi), frequency_hz)


class SweepKind(CurveKind):
    """Amplitude against frequency at a fixed voltage."""

    name = "sweep"

    def swept(self, voltage, frequency_hz) -> np.ndarray:
        return np.asarray(frequency_hz)

    def abscissa(self, curve) -> tuple[np.ndarray, str]:
        return curve.frequency_hz, _FREQUENCY_LABEL

    def fixed(self, curve) -> str:
        return f" at {np.median(curve.voltage):.4g} V"

    def _label_suffix(self, curve) -> str:
        return f"-{curve.voltage[0]:.4g}V"

    def grid(self, curve, points: int):
        lo, hi = float(np.min(curve.frequency_hz)), float(np.max(curve.frequency_hz))
        pad = 0.05 * (hi - lo)
        f = np.linspace(max(lo - pad, 1e-6), hi + pad, points)
        return f, np.full(points, float(np.median(curve.voltage))), 2 * np.pi * f

    def synthetic_points(self, voltages, frequency_hz):
        U = np.atleast_1d(np.asarray(voltages, float))
        f = None if frequency_hz is None else np.atleast_1d(np.asarray(frequency_hz, float))
        if f is None or U.size != 1:
            raise PiezobeamError("a sweep needs one voltage and an array of frequencies")
        return np.full(f.size, U[0]), f


#: Kind name -> its (shared, stateless) CurveKind, in the order of ``KINDS``.
CURVE_KINDS: Mapping[str, CurveKind] = MappingProxyType(
    {k.name: k for k in (AmplitudeKind(), BackboneKind(), SweepKind())})


def curve_kind(name: str) -> CurveKind | None:
    """The CurveKind of a kind name, None if there is no such kind."""
    try:
        return CURVE_KINDS.get(name)
    except TypeError:  # unhashable
        return None


def _named(name: str) -> CurveKind:
    return CURVE_KINDS[name]


def _follow(amp, stable, abscissa):
    """Continuation: in increasing ``abscissa``, the stable branch nearest the previous one."""
    order = np.argsort(abscissa, kind="stable")
    out = np.full(abscissa.size, np.nan)
    previous = 0.0
    for i in order:
        ok = np.isfinite(amp[i]) & stable[i]
        if not ok.any():
            ok = np.isfinite(amp[i])
        if not ok.any():
            continue
        candidates = np.where(ok, amp[i], np.nan)
        previous = candidates[np.nanargmin(np.abs(candidates - previous))]
        out[i] = previous
    return out
