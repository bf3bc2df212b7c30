"""Backbone curves: the resonance peak a slow sweep reaches against voltage (paper Fig. 4),
and the free undamped backbone Omega(A).

Without excitation the parametric terms vanish, so the free backbone of eq. (26) is
Omega^2 = (c + 3/4 eps1 A^2) / m whatever g.  The resonance peak at each voltage is the
larger of the peaks a slow sweep up and a slow sweep down reach (:mod:`piezobeam.hb.path`):
the top of the response curve (where its two frequencies merge,
Omega^2 = kappa / m - d^2 P^2 / (2 m^2 Q^2), kappa = c + 3/4 eps1 A^2) when a sweep passes
over it, else the last stable state before a fold.  A higher top that no sweep reaches is
kept apart as unreachable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frequency import band_to_omega, keyword_arguments
from ..results import ResultMixin, Status, json_value
from . import _plot
from .balance import amplitude_terms
from .path import reachable_peaks

__all__ = ["Backbone", "backbone", "free_backbone"]


def free_backbone(osc, amplitude):
    """Free undamped backbone Omega(A) = sqrt((c + 3/4 eps1 A^2) / m), rad/s.

    Parameters
    ----------
    osc : SingleModeOscillator
    amplitude : array_like
        A, units of p.

    Returns
    -------
    ndarray
        NaN where the softening stiffness c + 3/4 eps1 A^2 is not positive.
    """
    A = np.asarray(amplitude, float)
    w = amplitude_terms(osc, A * A)[2] / osc.m
    return np.sqrt(np.where(w > 0, w, np.nan))


@dataclass(frozen=True, eq=False)
class Backbone(ResultMixin):
    """Peak amplitude against voltage within a frequency band, and the free backbone.

    Attributes
    ----------
    voltage : ndarray, shape (V,)
        U0, V.
    peak_modal_amplitude : ndarray, shape (V,)
        The resonance peak a slow sweep reaches, A in units of p (0 at U0 = 0; NaN where
        the state runs away).
    peak_omega : ndarray, shape (V,)
        Omega at which it occurs, rad/s (NaN where there is no peak).
    peak_sweep : ndarray of str, shape (V,)
        The sweep direction that reaches it ('up' or 'down').
    peak_kind : ndarray of str, shape (V,)
        'top' (of the response curve), 'fold' (the last stable state before a jump),
        'grid' or 'edge' (:class:`~piezobeam.hb.path.SweepPath`).
    unreachable_modal_amplitude, unreachable_omega : ndarray, shape (V,)
        A higher top of the response curve that no sweep reaches (NaN where there is none).
    free_modal_amplitude, free_omega : ndarray, shape (M,)
        The free undamped backbone.
    shape_at_point, strain_per_unit_p, strain_limit : float
    amplitude_label : str
    """

    voltage: np.ndarray
    peak_modal_amplitude: np.ndarray
    peak_omega: np.ndarray
    free_modal_amplitude: np.ndarray
    free_omega: np.ndarray
    peak_sweep: np.ndarray | None = None
    peak_kind: np.ndarray | None = None
    unreachable_modal_amplitude: np.ndarray | None = None
    unreachable_omega: np.ndarray | None = None
    shape_at_point: float = 1.0
    strain_per_unit_p: float = float("nan")
    strain_limit: float = 1e-4
    amplitude_label: str = "amplitude A"

    @property
    def success(self) -> bool:
        """False when the peak at some voltage runs away or lies outside the band (NaN)."""
        return bool(np.all(np.isfinite(self.peak_modal_amplitude)))

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NO_SOLUTION)

    @property
    def message(self) -> str:
        bad = int(np.sum(~np.isfinite(self.peak_modal_amplitude)))
        return "ok" if bad == 0 else f"no bounded peak in the band at {bad} of {self.voltage.size} voltage(s)"

    @property
    def counters(self) -> dict[str, int]:
        return {"voltages": int(self.voltage.size)}

    def to_dict(self) -> dict:
        """Per voltage the peak frequency (Hz), its amplitude at the point (m), peak strain,
        sweep and kind; ``success``, ``status``, ``message``."""
        return json_value(self._core() | self.counters | {
            "voltage_v": self.voltage, "peak_frequency_hz": self.peak_frequency_hz,
            "peak_amplitude_m": self.peak_amplitude_at_point, "peak_strain": self.peak_strain,
            "peak_sweep": self.peak_sweep, "peak_kind": self.peak_kind})

    @property
    def peak_frequency_hz(self) -> np.ndarray:
        return self.peak_omega / (2 * np.pi)

    @property
    def peak_amplitude_at_point(self) -> np.ndarray:
        return abs(self.shape_at_point) * self.peak_modal_amplitude

    @property
    def peak_strain(self) -> np.ndarray:
        return abs(self.strain_per_unit_p) * self.peak_modal_amplitude

    def plot(self, ax=None):
        """Peak amplitude against peak frequency, with the free backbone.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax = _plot.axes(ax)
        s = abs(self.shape_at_point)
        ax.plot(self.free_omega / _plot.TWO_PI, s * self.free_modal_amplitude, "--", color="0.4",
                label="free undamped backbone")
        ax.plot(self.peak_frequency_hz, self.peak_amplitude_at_point, "o-", color="C0", ms=4,
                label="resonance peak (reached by a slow sweep)")
        if self.unreachable_modal_amplitude is not None and np.isfinite(self.unreachable_modal_amplitude).any():
            ax.plot(self.unreachable_omega / _plot.TWO_PI, s * self.unreachable_modal_amplitude, "o", mfc="none",
                    color="0.5", ms=4, label="top of the curve no sweep reaches")
        ax.set_xlabel("resonance frequency (Hz)")
        ax.set_ylabel(self.amplitude_label)
        ax.set_ylim(bottom=0)
        _plot.shade_extrapolated(ax, _plot.amplitude_limit(
            self.strain_limit, self.strain_per_unit_p, self.shape_at_point), self.strain_limit)
        ax.legend(loc="best", fontsize="small")
        return ax


@keyword_arguments()
def backbone(osc, *, omega_band=None, band_hz=None, voltages, points=400, shape_at_point=1.0,
             strain_per_unit_p=float("nan"), strain_limit=1e-4, amplitude_label="amplitude A"):
    """The resonance peak a slow sweep reaches in a frequency band, for each voltage (Fig. 4).

    Parameters
    ----------
    osc : SingleModeOscillator
    omega_band : (float, float), keyword
        Omega range near the mode, rad/s; a peak outside it is NaN.
    band_hz : (float, float), keyword
        The same in Hz (instead of ``omega_band``).
    voltages : array_like, shape (V,), keyword
        U0 >= 0, V.
    points : int
        Unused (the peaks are located exactly, :func:`~piezobeam.hb.path.reachable_peaks`);
        kept for compatibility.

    Returns
    -------
    Backbone

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator, backbone
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)
    >>> b = backbone(osc, omega_band=(0.8, 1.2), voltages=[0.005, 0.01])
    >>> bool(b.peak_omega[1] < b.peak_omega[0] < 1.0)
    True
    """
    omega_band = band_to_omega(omega_band, band_hz)
    voltages = np.atleast_1d(np.asarray(voltages, float))
    rows = [_peak(osc, u, omega_band=omega_band) for u in voltages]
    amp, om, sweep, kind, top_a, top_w = (np.array(v) for v in zip(*rows))
    amp, om, top_a, top_w = (np.asarray(v, float) for v in (amp, om, top_a, top_w))
    top = np.nanmax(np.concatenate([amp, [0.0]]))
    free_a = np.linspace(0.0, 1.1 * top, 200)
    return Backbone(voltage=voltages, peak_modal_amplitude=amp, peak_omega=om, free_modal_amplitude=free_a,
                    free_omega=free_backbone(osc, free_a), peak_sweep=sweep, peak_kind=kind,
                    unreachable_modal_amplitude=top_a, unreachable_omega=top_w, shape_at_point=float(shape_at_point),
                    strain_per_unit_p=float(strain_per_unit_p), strain_limit=float(strain_limit),
                    amplitude_label=amplitude_label)


def _peak(osc, voltage, *, omega_band):
    """(A, Omega, sweep, kind, unreachable A, unreachable Omega) at one voltage (NaN outside the band)."""
    a, w, sweep, kind, top_a, top_w = (v[0] for v in reachable_peaks(osc, [voltage]))
    if voltage == 0:
        return 0.0, w, "", "top", np.nan, np.nan
    lo, hi = min(omega_band), max(omega_band)
    if not lo <= w <= hi:
        return np.nan, np.nan, "", "", np.nan, np.nan
    unreachable = kind == "fold" and top_a > a and lo <= top_w <= hi
    return a, w, str(sweep), str(kind), (top_a if unreachable else np.nan), (top_w if unreachable else np.nan)
