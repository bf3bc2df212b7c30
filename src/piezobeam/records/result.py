"""Results of the harmonic extraction: one row per record, and the table of all rows.

Both follow the result protocol of :mod:`piezobeam.results`: ``success``, ``status``,
``message``, ``counters``, ``to_dict()``, read-only arrays and ``plot(ax=None)``.  A record
that did not settle is NOT_CONVERGED: its last periods were fitted, a longer record is needed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..results import Status, json_value, new_axes
from .record import StepNames

__all__ = ["RecordHarmonics", "HarmonicsTable"]


def _readonly(values, dtype=float) -> np.ndarray:
    out = np.array(values, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class RecordHarmonics(StepNames):
    """The steady-state displacement harmonics of one record.

    w(t') ~ amplitude[0] + sum_k amplitude[k] cos(k Omega t' + phase[k]), t' the time from a
    positive maximum of the drive U = U0 cos(Omega t') (or from the record's t = 0 with
    ``reference='time'``).

    Attributes
    ----------
    amplitude, amplitude_se : ndarray, shape (H+1,)
        Harmonics of w and their standard errors, m; index 0 is the mean (signed; NaN for a
        velocity or acceleration record, which does not contain it).
    phase, phase_se : ndarray, shape (H+1,)
        Phases, rad, in (-pi, pi]; index 0 is NaN, and all are NaN without a reference.
    noise : float
        Standard deviation of the residual of the fit, in SI units of the measured quantity.
    drift : float
        Relative difference |c_a - c_b| / |c| of the harmonics fitted on the first and the
        second half of the periods used.
    settled : bool
    periods_used, periods_discarded : int
        Whole periods fitted, and periods discarded as transient before them.
    transient_s : float
        Time discarded, s.
    success, status, message, counters
        The result protocol (properties): ``success`` is ``settled``; the counters are
        ``periods_used``, ``periods_discarded`` and ``samples_used``.
    frequency_hz, stated_frequency_hz : float
        Omega / 2 pi used (refined from the drive where there is one) and as stated.
    voltage, drive_amplitude : float
        U0 as stated (else the drive's) and the drive's fundamental amplitude, V.
    point : float
        m, NaN if unknown.
    source, line, step, label, kind, mode, quantity, unit
        Where the record came from and what it measured.
    """

    source: str
    line: int
    step: int | None
    label: str
    kind: str
    mode: int | None
    quantity: str
    unit: str
    frequency_hz: float
    stated_frequency_hz: float
    voltage: float
    drive_amplitude: float
    point: float
    amplitude: np.ndarray
    phase: np.ndarray
    amplitude_se: np.ndarray
    phase_se: np.ndarray
    noise: float
    drift: float
    settled: bool
    periods_used: int
    periods_discarded: int
    samples_used: int
    transient_s: float

    def __post_init__(self) -> None:
        for name in ("amplitude", "phase", "amplitude_se", "phase_se"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def success(self) -> bool:
        """The record settled (``settled``)."""
        return bool(self.settled)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    @property
    def message(self) -> str:
        if self.settled:
            return f"{self.name}: settled; {self.periods_used} period(s) fitted"
        return (f"{self.name}: did not settle; its last {self.periods_used} period(s) were fitted "
                "(a longer record is needed)")

    @property
    def counters(self) -> dict[str, int]:
        return {"periods_used": int(self.periods_used), "periods_discarded": int(self.periods_discarded),
                "samples_used": int(self.samples_used)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, SI (docs/records.md): lists over k = 0..H, index 0 the mean."""
        from .record import QUANTITIES

        return json_value({"success": self.success, "status": self.status.value, "message": self.message,
                "source": self.source, "line": self.line, "step": self.step, "label": self.label,
                "kind": self.kind, "mode": self.mode, "quantity": self.quantity,
                "frequency_hz": self.frequency_hz, "stated_frequency_hz": self.stated_frequency_hz,
                "voltage_v": self.voltage, "drive_amplitude_v": self.drive_amplitude, "point_m": self.point,
                "amplitude_m": self.amplitude.tolist(), "amplitude_se_m": self.amplitude_se.tolist(),
                "phase_rad": self.phase.tolist(), "phase_se_rad": self.phase_se.tolist(),
                "noise": self.noise, "noise_unit": QUANTITIES[self.quantity][1], "drift": self.drift,
                "settled": self.settled, "periods_used": self.periods_used,
                "periods_discarded": self.periods_discarded, "samples_used": self.samples_used,
                "transient_s": self.transient_s})

    def plot(self, ax: Any = None) -> Any:
        """Harmonic amplitudes |w_k| (k = 0..H) with 2-sigma bars on a log scale; returns the Axes."""
        ax = new_axes(ax)
        k = np.arange(self.amplitude.size)
        a = np.abs(self.amplitude)
        bar = 2e3 * self.amplitude_se
        ax.errorbar(k, a * 1e3, yerr=[np.minimum(bar, 0.9e3 * a), bar], marker="o", ls="none", capsize=2)
        ax.set_yscale("log")
        ax.set_xticks(k)
        ax.set_xlabel("harmonic k (0: |mean|)")
        ax.set_ylabel("harmonic amplitude of w (mm)")
        ax.set_title(f"{self.name}, {self.frequency_hz:.6g} Hz" + ("" if self.settled else " (not settled)"))
        return ax


@dataclass(frozen=True, eq=False)
class HarmonicsTable:
    """Harmonics 0..H of a set of records (one row each), from :func:`extract_harmonics`.

    Attributes
    ----------
    rows : tuple of RecordHarmonics
    harmonics : int
        H.
    reference : str
        What the phases are relative to ('auto', 'drive' or 'time').
    frequency_hz, voltage, point : ndarray, shape (n,)
    amplitude, amplitude_se, phase, phase_se : ndarray, shape (n, H+1)
    noise, drift : ndarray, shape (n,)
    settled : ndarray of bool, shape (n,)
    periods_used, periods_discarded : ndarray of int, shape (n,)
    success : bool
        Every record settled.
    message : str
    warnings : tuple of str
        What was discarded or noticed while reading and extracting.
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when a record did not settle (property).
    counters : dict
        ``periods_fitted`` and ``samples_fitted``: the periods and samples fitted in all the
        records (property).
    """

    rows: tuple
    harmonics: int
    reference: str
    frequency_hz: np.ndarray
    voltage: np.ndarray
    point: np.ndarray
    amplitude: np.ndarray
    amplitude_se: np.ndarray
    phase: np.ndarray
    phase_se: np.ndarray
    noise: np.ndarray
    drift: np.ndarray
    settled: np.ndarray
    periods_used: np.ndarray
    periods_discarded: np.ndarray
    success: bool
    message: str
    warnings: tuple = ()

    @classmethod
    def build(cls, rows, harmonics: int, reference: str, warnings=()) -> HarmonicsTable:
        col = lambda name, dtype=float: _readonly([getattr(r, name) for r in rows], dtype)  # noqa: E731
        settled = col("settled", bool)
        bad = [r.name for r in rows if not r.settled]
        message = (f"{len(rows)} record(s), all settled" if not bad else
                   f"{len(bad)} of {len(rows)} record(s) did not settle: {', '.join(bad)} "
                   "(their last periods were fitted; a longer record is needed)")
        return cls(rows=tuple(rows), harmonics=harmonics, reference=reference,
                   frequency_hz=col("frequency_hz"), voltage=col("voltage"), point=col("point"),
                   amplitude=col("amplitude"), amplitude_se=col("amplitude_se"), phase=col("phase"),
                   phase_se=col("phase_se"), noise=col("noise"), drift=col("drift"), settled=settled,
                   periods_used=col("periods_used", int), periods_discarded=col("periods_discarded", int),
                   success=not bad, message=message, warnings=tuple(warnings))

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    @property
    def counters(self) -> dict[str, int]:
        return {"periods_fitted": int(np.sum(self.periods_used)),
                "samples_fitted": int(sum(r.samples_used for r in self.rows))}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: options, success, status, message, counters, warnings and one entry per record."""
        return {"harmonics": self.harmonics, "reference": self.reference, "success": self.success,
                "status": self.status.value, **self.counters, "message": self.message,
                "warnings": list(self.warnings), "records": [r.to_dict() for r in self.rows]}

    def curves(self, point: float | None = None):
        """The fundamental amplitudes as :class:`piezobeam.identify.data.Curve` objects, grouped
        by label: what :func:`piezobeam.identify.data.read_csv` makes of :meth:`to_csv`'s file
        (``point``, m, for rows without one)."""
        from ..identify.data import parse_csv

        return parse_csv(self.to_csv(), "<harmonics>", point=point)

    def to_csv(self, path=None, unit: str = "mm", point_unit: str = "mm") -> str:
        """Write the measurement CSV that ``piezobeam identify`` reads (docs/records.md)."""
        from .table import write_table

        return write_table(self, path, unit=unit, point_unit=point_unit)

    def plot(self, ax: Any = None) -> Any:
        """Harmonic amplitudes (with 2-sigma bars, the lower cut at a tenth of the value on the
        log scale) against voltage, or against frequency when
        the voltage is constant.  Returns the matplotlib Axes."""
        ax = new_axes(ax, size=(6.4, 4.2))
        by_frequency = np.ptp(self.voltage) <= 1e-9 * max(np.nanmax(np.abs(self.voltage)), 1e-300) \
            and len(self) > 1
        x = self.frequency_hz if by_frequency else self.voltage
        order = np.argsort(x)
        for k in range(self.harmonics + 1):
            a = np.abs(self.amplitude[order, k])
            if not np.any(np.isfinite(a)) or not np.any(a > 0):
                continue
            bar = 2e3 * self.amplitude_se[order, k]
            ax.errorbar(x[order], a * 1e3, yerr=[np.minimum(bar, 0.9e3 * a), bar], marker="o", ms=3,
                        capsize=2, label="|mean|" if k == 0 else ("fundamental" if k == 1 else f"{k} Omega"))
        ax.set_yscale("log")
        ax.set_xlabel("frequency (Hz)" if by_frequency else "voltage amplitude U0 (V)")
        ax.set_ylabel("harmonic amplitude of w (mm)")
        ax.set_title("steady-state harmonics" + ("" if self.success else " (not all settled)"))
        ax.legend(fontsize="small")
        return ax
