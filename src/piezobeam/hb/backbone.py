"""Backbone curves: the peak of the frequency response against voltage (paper Fig. 4), and
the free undamped backbone Omega(A).

Without excitation the parametric terms vanish, so the free backbone of eq. (26) is
Omega^2 = (c + 3/4 eps1 A^2) / m whatever g.  The forced, damped peak lies where the two
frequencies of the amplitude-parametrised response merge (:mod:`piezobeam.hb.frf`):
Omega^2 = kappa / m - d^2 P^2 / (2 m^2 Q^2), kappa = c + 3/4 eps1 A^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _plot
from .frf import _sides, peak_amplitudes, search_range
from .steady import harmonic_balance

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
    w = (osc.c + 0.75 * osc.eps1 * A * A) / osc.m
    return np.sqrt(np.where(w > 0, w, np.nan))


@dataclass(frozen=True, eq=False)
class Backbone:
    """Peak amplitude against voltage within a frequency band, and the free backbone.

    Attributes
    ----------
    voltage : ndarray, shape (V,)
        U0, V.
    peak_amplitude : ndarray, shape (V,)
        Largest steady amplitude A in the band, units of p (0 at U0 = 0; NaN where no
        bounded state exists).
    peak_omega : ndarray, shape (V,)
        Omega at which it occurs, rad/s (NaN where there is no peak).
    free_amplitude, free_omega : ndarray, shape (M,)
        The free undamped backbone.
    shape_at_point, strain_per_unit_p, strain_limit : float
    amplitude_label : str
    """

    voltage: np.ndarray
    peak_amplitude: np.ndarray
    peak_omega: np.ndarray
    free_amplitude: np.ndarray
    free_omega: np.ndarray
    shape_at_point: float = 1.0
    strain_per_unit_p: float = float("nan")
    strain_limit: float = 1e-4
    amplitude_label: str = "amplitude A"

    @property
    def peak_frequency_hz(self) -> np.ndarray:
        return self.peak_omega / (2 * np.pi)

    @property
    def peak_amplitude_at_point(self) -> np.ndarray:
        return abs(self.shape_at_point) * self.peak_amplitude

    @property
    def peak_strain(self) -> np.ndarray:
        return abs(self.strain_per_unit_p) * self.peak_amplitude

    def plot(self, ax=None):
        """Peak amplitude against peak frequency, with the free backbone.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax = _plot.axes(ax)
        s = abs(self.shape_at_point)
        ax.plot(self.free_omega / _plot.TWO_PI, s * self.free_amplitude, "--", color="0.4",
                label="free undamped backbone")
        ax.plot(self.peak_frequency_hz, self.peak_amplitude_at_point, "o-", color="C0", ms=4,
                label="resonance peak")
        ax.set_xlabel("resonance frequency (Hz)")
        ax.set_ylabel(self.amplitude_label)
        ax.set_ylim(bottom=0)
        _plot.shade_extrapolated(ax, _plot.amplitude_limit(
            self.strain_limit, self.strain_per_unit_p, self.shape_at_point), self.strain_limit)
        ax.legend(loc="best", fontsize="small")
        return ax


def backbone(osc, voltages, omega_band, *, points=400, shape_at_point=1.0,
             strain_per_unit_p=float("nan"), strain_limit=1e-4, amplitude_label="amplitude A"):
    """Peak steady amplitude in a frequency band for each voltage (paper Fig. 4).

    The peak is either a top of the response curve (zero discriminant, located to machine
    precision) or, if the curve is still rising there, the amplitude at a band edge.

    Parameters
    ----------
    osc : SingleModeOscillator
    voltages : array_like, shape (V,)
        U0 >= 0, V.
    omega_band : (float, float)
        Omega range near the mode, rad/s.
    points : int
        Frequency grid used to bracket the peaks.

    Returns
    -------
    Backbone

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator, backbone
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)
    >>> b = backbone(osc, [0.005, 0.01], (0.8, 1.2))
    >>> bool(b.peak_omega[1] < b.peak_omega[0] < 1.0)
    True
    """
    voltages = np.atleast_1d(np.asarray(voltages, float))
    grid = np.linspace(omega_band[0], omega_band[1], int(points))
    states = harmonic_balance(osc, grid[None, :], voltages[:, None])
    peaks = [_peak(osc, u, grid, states.amplitude[i]) for i, u in enumerate(voltages)]
    amp, om = (np.array(v, float) for v in zip(*peaks))
    top = np.nanmax(np.concatenate([amp, [0.0]]))
    free_a = np.linspace(0.0, 1.1 * top, 200)
    return Backbone(voltage=voltages, peak_amplitude=amp, peak_omega=om, free_amplitude=free_a,
                    free_omega=free_backbone(osc, free_a), shape_at_point=float(shape_at_point),
                    strain_per_unit_p=float(strain_per_unit_p), strain_limit=float(strain_limit),
                    amplitude_label=amplitude_label)


def _peak(osc, voltage, grid, amplitude):
    """(A, Omega) of the largest steady amplitude in the band for one voltage."""
    finite = np.isfinite(amplitude) & (amplitude > 0)
    if not finite.any():  # unforced (only p = 0) or no bounded state at all
        return (0.0 if np.any(amplitude == 0) else np.nan), np.nan
    i = np.unravel_index(np.argmax(np.where(finite, amplitude, -1.0)), amplitude.shape)
    best = (float(amplitude[i]), float(grid[i[0]]))
    x_range = search_range(osc, voltage, (grid[0], grid[-1]), amplitude)
    for a in peak_amplitudes(osc, voltage, x_range):
        w = _sides(osc, voltage, a * a)
        if not np.isfinite(w).any():
            continue
        omega = float(np.sqrt(np.nanmean(w)))
        if grid[0] <= omega <= grid[-1] and a > best[0]:
            best = (float(a), omega)
    return best
