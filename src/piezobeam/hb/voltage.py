"""Amplitude against voltage at a fixed frequency (the paper's Figs. 2 and 3).

At fixed Omega and amplitude A the balance equations give the voltage explicitly:
with P = U0 p, Q = U0 q (p = f + 3/4 g A^2, q = f + 1/4 g A^2),

    U0(A) = A sqrt(K^2 / p^2 + D^2 / q^2),

so the curve A(U0) is traced smoothly through its folds by sweeping A.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frequency import keyword_arguments, to_omega
from ..errors import PiezobeamError
from ..results import json_value
from . import _plot
from ._view import StatesView
from .balance import amplitude_terms
from .stability import stable_at
from .steady import harmonic_balance

__all__ = ["AmplitudeVoltage", "amplitude_vs_voltage", "voltage_curve"]


@keyword_arguments()
def voltage_curve(osc, *, omega, amplitudes):
    """U0 for which A is a single-harmonic steady amplitude at Omega, and its stability.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega : float, keyword
        Omega, rad/s.
    amplitudes : array_like, shape (M,), keyword
        A, units of p.

    Returns
    -------
    voltage : ndarray, shape (M,)
        U0, V (NaN where p = 0 or q = 0).
    stable : ndarray of bool, shape (M,)
    """
    A = np.asarray(amplitudes, float)
    X = A * A
    p, q, kappa = amplitude_terms(osc, X)
    K = kappa - osc.m * omega**2
    with np.errstate(divide="ignore", invalid="ignore"):
        U = A * np.sqrt((K / p) ** 2 + (osc.damping_at(A, omega=omega) * omega / q) ** 2)
    U = np.where(np.isfinite(U), U, np.nan)
    return U, stable_at(osc, omega=omega, voltage=U, amplitude=A)


@dataclass(frozen=True, eq=False)
class AmplitudeVoltage(StatesView):
    """Steady amplitude against voltage amplitude at one excitation frequency.

    Attributes
    ----------
    states : SteadyStates, shape (V,)
        All branches at each voltage.
    linear_modal_amplitude : ndarray, shape (V,)
        |f U0| / sqrt((c - m Omega^2)^2 + (d Omega)^2), units of p.
    curve_modal_amplitude, curve_voltage : ndarray, shape (M,)
        The amplitude-parametrised curve (for drawing through folds).
    curve_stable : ndarray of bool, shape (M,)
    strain_limit : float
    amplitude_label : str
        (``strain_limit`` and ``amplitude_label`` by keyword.)
    """

    linear_modal_amplitude: np.ndarray
    curve_modal_amplitude: np.ndarray
    curve_voltage: np.ndarray
    curve_stable: np.ndarray

    @property
    def voltage(self) -> np.ndarray:
        return self.states.voltage

    @property
    def omega(self) -> float:
        return float(self.states.omega.flat[0])

    @property
    def linear_amplitude_at_point(self) -> np.ndarray:
        """|Phi(x)| times ``linear_modal_amplitude``, shape (V,), physical units (m)."""
        return abs(self.states.shape_at_point) * self.linear_modal_amplitude

    def plot(self, ax=None):
        """Non-linear branches (stable solid, unstable dashed) beside the linear prediction.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax = _plot.axes(ax)
        s = abs(self.states.shape_at_point)
        _plot.branches(ax, self.curve_voltage, s * self.curve_modal_amplitude, self.curve_stable,
                       label="harmonic balance")
        ax.plot(self.voltage, self.linear_amplitude_at_point, ":", color="0.3", label="linear")
        ax.set_xlim(0, np.nanmax(self.voltage))
        ax.set_ylim(0, 1.1 * np.nanmax(np.concatenate([
            s * self.curve_modal_amplitude[np.isfinite(self.curve_voltage)], [np.nanmax(self.amplitude_at_point)]])))
        ax.set_title(f"f = {self.omega / _plot.TWO_PI:.6g} Hz", fontsize="medium")
        return self._finish_plot(ax, "voltage amplitude U0 (V)")

    @property
    def counters(self) -> dict[str, int]:
        """``voltages``: the voltages solved at (``points`` is the list of their states)."""
        return {"voltages": int(self.states.count.size)}

    def to_dict(self) -> dict:
        """``points``: per voltage ``voltage_v``, ``frequency_hz`` and each state's
        ``amplitude_m``, ``stable``, ``peak_strain`` (as ``piezobeam response --json``); the
        linear amplitudes at the point, ``strain_limit``, ``success``, ``status``, ``message``."""
        return json_value(self._core() | self.counters | {
            "points": self.states.records(), "linear_amplitude_m": self.linear_amplitude_at_point,
            "strain_limit": self.strain_limit})


def _voltages(voltages) -> np.ndarray:
    try:
        out = np.atleast_1d(np.asarray(voltages, float))
    except (TypeError, ValueError):
        raise PiezobeamError(f"voltages: expected numbers, got {voltages!r:.60}") from None
    if out.ndim != 1 or out.size == 0 or not np.all(np.isfinite(out)) or np.any(out < 0):
        raise PiezobeamError(f"voltages: expected a non-empty 1-D array of finite amplitudes >= 0 V, "
                             f"got {np.array2string(out.ravel()[:5])} (shape {out.shape})")
    return out


@keyword_arguments()
def amplitude_vs_voltage(osc, *, omega=None, frequency_hz=None, voltages, shape_at_point=1.0,
                         strain_per_unit_p=float("nan"), strain_limit=1e-4,
                         amplitude_label="amplitude A", curve_points=2000):
    """Steady states at one frequency for a range of voltage amplitudes (paper Figs. 2/3).

    Parameters
    ----------
    osc : SingleModeOscillator
    omega : float, keyword
        Omega, rad/s; or give ``frequency_hz`` (Hz).
    frequency_hz : float, keyword
        Omega / 2 pi, Hz (instead of ``omega``).
    voltages : array_like, shape (V,), keyword
        U0 >= 0, V.
    shape_at_point, strain_per_unit_p, strain_limit, amplitude_label
        As for :func:`~piezobeam.hb.frf.frequency_response`.
    curve_points : int
        Points of the amplitude-parametrised curve.

    Returns
    -------
    AmplitudeVoltage

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator, amplitude_vs_voltage
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)
    >>> r = amplitude_vs_voltage(osc, omega=1.0, voltages=[0.001, 0.01])
    >>> bool(r.states.modal_amplitude[1, 0] < r.linear_modal_amplitude[1])
    True
    """
    voltages = _voltages(voltages)
    omega = float(to_omega(omega, frequency_hz))
    states = harmonic_balance(osc, omega=omega, voltage=voltages, shape_at_point=shape_at_point,
                              strain_per_unit_p=strain_per_unit_p)
    linear = osc.linear_amplitude(omega=omega, voltage=voltages)
    top = np.nanmax(np.concatenate([states.modal_amplitude.ravel(), [0.0]]))
    if top == 0:
        top = float(np.nanmax(np.where(np.isfinite(linear), linear, 0.0)))
    A = np.linspace(0.0, 1.05 * top, int(curve_points)) if top > 0 else np.zeros(1)
    U, stable = voltage_curve(osc, omega=omega, amplitudes=A)
    inside = U <= voltages.max()
    return AmplitudeVoltage(states=states, linear_modal_amplitude=linear, curve_modal_amplitude=A,
                            curve_voltage=np.where(inside, U, np.nan),
                            curve_stable=stable & inside, strain_limit=float(strain_limit),
                            amplitude_label=amplitude_label)
