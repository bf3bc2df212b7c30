"""Continuous sine-sweep records: harmonics along the sweep, its jump and its peak.

A continuous sweep is one record whose drive frequency changes slowly (a chirp, any law).
The drive channel gives its phase: between two rising zero crossings of U(t) the phase
advances by 2 pi, linearly in time within the cycle, so theta(t) with U = U0 cos theta is
known at every sample (the rising crossing is theta = -pi/2).  The response is fitted on
windows of ``cycles`` drive cycles to [1, cos k theta, sin k theta] (k = 1..H) -- harmonics
relative to the drive, as :func:`~piezobeam.records.extract_harmonics` reports them -- and
the drive on [cos theta, sin theta] for its amplitude.  Each window is quasi-steady: its
frequency is the cycles over its duration.

The sweep's **jump** and **peak** are those the time integration's sweeps report
(:meth:`piezobeam.integrate.SweepCurve.jump` and ``peak``, one definition for simulated and
measured sweeps): the jump starts at the last calm window before the transient around the
largest change of ln A (kept if the amplitudes before and after differ by more than
``jump_ratio``), the peak is the largest amplitude of a calm window (not the overshoot after
a jump).  Their frequencies carry the standard error a uniform distribution over the window
spacing gives.  A sweep up (frequency rising) gives ``jump_up_hz``, a sweep down
``jump_down_hz``.  The sweep must be slow: a finite rate moves the jump (docs/records.md gives
measured offsets), which the standard errors do not include.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DataError
from ..integrate.results import SweepCurve
from ..results import Status, json_value, new_axes
from .fourier import fit_window, polar
from .result import _readonly as _ro
from .steps import rising_crossings

__all__ = ["SweepHarmonics", "extract_sweep"]


@dataclass(frozen=True, eq=False)
class SweepHarmonics:
    """Harmonics of a continuous sweep, window by window, with its jump and peak.

    Attributes
    ----------
    frequency_hz, voltage : ndarray, shape (n,)
        Of each window (Hz; the drive's fundamental amplitude, V).
    amplitude, amplitude_se, phase, phase_se : ndarray, shape (n, H+1)
        Displacement harmonics of each window (m, rad), index 0 the mean, as
        :class:`~piezobeam.records.RecordHarmonics`.
    direction : {'up', 'down'}
    jump_hz : tuple (value, standard error) or None
    peak_m, peak_hz : tuple (value, standard error)
    point : float
        m (NaN if the record does not say).
    source : str
    success, status, message, counters
        The result protocol (properties): an extraction that cannot be done raises
        DataError, so a result is a SUCCESS; ``message`` says what was found, the counter
        ``windows`` how many windows were fitted.
    """

    frequency_hz: np.ndarray
    voltage: np.ndarray
    amplitude: np.ndarray
    amplitude_se: np.ndarray
    phase: np.ndarray
    phase_se: np.ndarray
    direction: str
    jump_hz: tuple | None
    peak_m: tuple
    peak_hz: tuple
    point: float
    source: str

    def observation(self, band_hz=None, point: float | None = None, *, jump_se_hz: float | None = None,
                    peak: bool = False):
        """The sweep's scalars as a :class:`~piezobeam.identify.sweeps.SweepObservation`.

        Parameters
        ----------
        band_hz : (float, float), optional
            Default the swept range.
        point : float, optional
            m; default the record's.
        jump_se_hz : float, optional
            Standard error of the jump frequency; default the window spacing's.  A finite
            sweep rate moves the jump by more than that (module docstring): state it.
        peak : bool
            Include the peak (the largest calm amplitude: after a jump onto a branch, the
            ringing is not calm, so a sweep that lands on its peak reports a later state).
        """
        from ..identify.sweeps import SweepObservation

        band = band_hz or (float(self.frequency_hz.min()), float(self.frequency_hz.max()))
        given = {}
        if self.jump_hz is not None:
            given[f"jump_{self.direction}_hz"] = (self.jump_hz[0], jump_se_hz or self.jump_hz[1])
        if peak:
            given.update(peak_m=self.peak_m, peak_hz=self.peak_hz)
        x = self.point if point is None else float(point)
        if not np.isfinite(x):
            raise DataError(f"{self.source}: the sweep's measurement point is not known: give point=")
        return SweepObservation(float(np.median(self.voltage)), band, x, **given)

    @property
    def success(self) -> bool:
        return True

    @property
    def status(self) -> Status:
        return Status.SUCCESS

    @property
    def message(self) -> str:
        jump = "no jump" if self.jump_hz is None else f"jump at {self.jump_hz[0]:.6g} Hz"
        return (f"{self.source}: sweep {self.direction}, {self.frequency_hz.size} windows "
                f"{self.frequency_hz.min():.6g} to {self.frequency_hz.max():.6g} Hz; {jump}; peak "
                f"{self.peak_m[0]:.5g} m at {self.peak_hz[0]:.6g} Hz")

    @property
    def counters(self) -> dict[str, int]:
        return {"windows": int(self.frequency_hz.size)}

    def plot(self, ax: Any = None) -> Any:
        """The fundamental amplitude of each window against its frequency, the peak and the
        jump marked; returns the Axes."""
        ax = new_axes(ax)
        ax.plot(self.frequency_hz, self.amplitude[:, 1] * 1e3, ".-", ms=2, lw=0.8, label=f"sweep {self.direction}")
        ax.plot([self.peak_hz[0]], [self.peak_m[0] * 1e3], "o", mfc="none", color="k", label="peak")
        if self.jump_hz is not None:
            ax.axvline(self.jump_hz[0], color="C3", ls=":", label="jump")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("fundamental amplitude of w (mm)")
        ax.legend(fontsize="small")
        return ax

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (docs/records.md): the windows' harmonics, the jump and the peak, and the
        protocol's ``success``, ``status``, ``message`` and ``windows``."""
        return json_value({
            "success": self.success, "status": self.status.value, "message": self.message, **self.counters,
            "source": self.source, "direction": self.direction, "point_m": self.point,
            "frequency_hz": self.frequency_hz, "voltage_v": self.voltage,
            "amplitude_m": self.amplitude, "amplitude_se_m": self.amplitude_se,
            "phase_rad": self.phase, "phase_se_rad": self.phase_se,
            "jump_hz": None if self.jump_hz is None else list(self.jump_hz),
            "peak_m": list(self.peak_m), "peak_hz": list(self.peak_hz)})


def extract_sweep(record, *, harmonics: int = 3, cycles: int = 1, jump_ratio: float = 1.5,
                  discard_s: float = 0.0) -> SweepHarmonics:
    """Harmonics of a continuous sweep record, its jump and its peak (module docstring).

    Parameters
    ----------
    record : Record
        A displacement record with its drive channel.
    harmonics : int
        H.
    cycles : int
        Drive cycles per window (>= 1).
    jump_ratio : float
        Smallest ratio of the amplitudes before and after a jump for it to count.
    discard_s : float
        Time from the record's start left out: the start-up transient (a sweep should start
        from a steady state, after a dwell at its first frequency).

    Returns
    -------
    SweepHarmonics

    Raises
    ------
    DataError
        Naming the record: no drive channel, not a displacement, too few drive cycles.
    """
    where = record.where()
    if record.drive is None:
        raise DataError(f"{where}: a continuous sweep needs the drive channel (drive_V) to follow its frequency")
    if record.quantity != "displacement":
        raise DataError(f"{where}: a continuous sweep is read from a displacement record, got {record.quantity}")
    if int(cycles) < 1 or int(harmonics) < 1 or not jump_ratio > 1:
        raise DataError(f"{where}: cycles and harmonics must be positive, jump_ratio above 1")
    drive, y = np.asarray(record.drive, float), np.asarray(record.response, float)
    finite = drive[np.isfinite(drive)]
    cross = rising_crossings(drive, 0.1 * np.percentile(np.abs(finite), 99.0)) if finite.size else np.empty(0)
    if cross.size < 2 * int(cycles) + 1:
        raise DataError(f"{where}: {max(cross.size - 1, 0)} drive cycle(s); a sweep needs at least "
                        f"{2 * int(cycles)} ({cycles} per window, two windows)")
    idx = np.arange(drive.size, dtype=float)
    theta = 2 * np.pi * np.interp(idx, cross, np.arange(cross.size)) - np.pi / 2
    rows = []
    first = int(np.searchsorted(cross, discard_s * record.sample_rate_hz))
    for j in range(first, cross.size - int(cycles), int(cycles)):
        a, b = int(np.ceil(cross[j])), int(np.ceil(cross[j + int(cycles)]))
        th = theta[a:b]
        cols = np.column_stack([np.ones(th.size)] + [f(k * th) for k in range(1, harmonics + 1)
                                                     for f in (np.cos, np.sin)])
        fy, fu = fit_window(cols, y[a:b]), fit_window(cols[:, :3], drive[a:b])
        if fy is None or fu is None:
            continue
        f_hz = int(cycles) * record.sample_rate_hz / (cross[j + int(cycles)] - cross[j])
        rows.append((f_hz, abs(fu.phasors[1]), *polar(fy)))
    if len(rows) < 16:
        raise DataError(f"{where}: {len(rows)} window(s) after discarding {discard_s:g} s; a sweep needs at least 16")
    f, u, amp, ph, sa, sp = (np.array(c) for c in zip(*rows))
    direction = "up" if f[-1] > f[0] else "down"
    curve = SweepCurve(f, amp[:, 1], amp[:, 1], True, "", True, np.zeros(0), direction=direction)
    df = float(np.median(np.abs(np.diff(f)))) / np.sqrt(12.0)
    jump = curve.jump()
    start = float("nan") if jump is None else jump.frequency_hz
    big = False
    if np.isfinite(start):  # the amplitude after the start departs by jump_ratio within 40 windows
        j = int(np.argmin(np.abs(f - start)))
        after = amp[j:j + 40, 1]
        big = bool(after.max() > jump_ratio * amp[j, 1] or amp[j, 1] > jump_ratio * after.min())
    f_peak, a_peak = curve.peak()
    k = int(np.argmin(np.abs(f - f_peak)))
    return SweepHarmonics(_ro(f), _ro(u), _ro(amp), _ro(sa), _ro(ph), _ro(sp), direction,
                          (float(start), df) if big else None, (float(a_peak), float(sa[k, 1])),
                          (float(f_peak), df), float(record.point), record.source)

