"""One measured time record, and the set of records read from files.

A :class:`Record` is one excitation step: a uniformly sampled response (displacement,
velocity or acceleration at a point), the stated excitation (frequency, voltage amplitude)
and, optionally, the drive voltage sampled beside it.  Values are SI.  Every sample keeps
the line it came from, so that errors name the file and the line (docs/records.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np

from ..errors import ParameterError

__all__ = ["Record", "Records", "QUANTITIES"]

#: Measured quantity -> (order n of the time derivative of w, SI unit).  Harmonic k of the
#: n-th derivative is (i k Omega)^n times harmonic k of w.
QUANTITIES = {"displacement": (0, "m"), "velocity": (1, "m/s"), "acceleration": (2, "m/s^2")}


def _frozen(values, dtype=float) -> np.ndarray:
    out = np.array(values, dtype=dtype)
    out.setflags(write=False)
    return out


class StepNames:
    """Names of a record that may be one step of a stepped record (``source``, ``step``)."""

    source: str
    step: int | None

    @property
    def name(self) -> str:
        """``source`` with the step, e.g. ``sweep.csv step 3``."""
        return self.source if self.step is None else f"{self.source} step {self.step}"

    @property
    def context(self) -> str:
        """``'step 3: '`` for a step of a stepped record, else empty (prefix of messages)."""
        return "" if self.step is None else f"step {self.step}: "


@dataclass(frozen=True, eq=False)
class Record(StepNames):
    """One excitation step of a measurement.

    Attributes
    ----------
    response : ndarray, shape (n,)
        The measured quantity in SI (m, m/s or m/s^2); NaN marks a missing sample.
    quantity : {'displacement', 'velocity', 'acceleration'}
    sample_rate_hz : float
        Samples per second.
    start_s : float
        Time of the first sample, s.
    frequency_hz : float
        Excitation frequency Omega / 2 pi as stated (header, step list) or found from the
        drive channel, Hz.
    voltage : float
        Stated voltage amplitude U0, V; NaN when only the drive channel can tell.
    point : float
        Measurement point x, m; NaN when not stated.
    drive : ndarray, shape (n,), or None
        The drive voltage U(t), V.
    lines : ndarray of int, shape (n,)
        Line (CSV) or sample index (HDF5) of each sample in ``source``.
    source : str
        The file (for HDF5: ``file.h5:/group``).
    label : str
        Curve label (``# curve = ...``); rows with one label form one curve for identify.
    kind, mode : str and int or None
        Curve kind and 1-based mode for identify (``# kind``, ``# mode``), if stated.
    unit : str
        Display unit of the measured quantity's displacement (the unit of the file's
        column when it is a length, else ``mm``).
    step : int or None
        1-based step of a stepped-sine record.
    notes : tuple of str
        What the reader discarded or noticed (warnings).
    """

    response: np.ndarray
    quantity: str
    sample_rate_hz: float
    start_s: float
    frequency_hz: float
    voltage: float = float("nan")
    point: float = float("nan")
    drive: np.ndarray | None = None
    lines: np.ndarray | None = None
    source: str = "<record>"
    label: str = ""
    kind: str = ""
    mode: int | None = None
    unit: str = "mm"
    step: int | None = None
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self):
        if self.quantity not in QUANTITIES:
            raise ParameterError("quantity", f"expected one of {', '.join(QUANTITIES)}, got {self.quantity!r}")
        object.__setattr__(self, "response", _frozen(self.response))
        n = self.response.size
        if self.drive is not None:
            object.__setattr__(self, "drive", _frozen(self.drive))
        lines = np.arange(1, n + 1) if self.lines is None else self.lines
        object.__setattr__(self, "lines", _frozen(lines, dtype=np.int64))

    def __len__(self) -> int:
        return self.response.size

    @property
    def time(self) -> np.ndarray:
        """Sample times, s, shape (n,)."""
        return self.start_s + np.arange(len(self)) / self.sample_rate_hz

    @property
    def derivative(self) -> int:
        """Order n of the time derivative of w that was measured (0, 1 or 2)."""
        return QUANTITIES[self.quantity][0]


    def where(self, index: int | None = None) -> str:
        """``source:line`` of sample ``index`` (default: the first), for messages."""
        lines = cast(np.ndarray, self.lines)  # filled by __post_init__
        line = int(lines[0 if index is None else index]) if len(self) else 0
        return f"{self.source}:{line}"

    def slice(self, start: int, stop: int, **changes) -> Record:
        """Samples ``start:stop`` as a record of their own (``changes`` replace fields)."""
        from dataclasses import replace

        drive = None if self.drive is None else self.drive[start:stop]
        lines = cast(np.ndarray, self.lines)  # filled by __post_init__
        return replace(self, response=self.response[start:stop], drive=drive, lines=lines[start:stop],
                       start_s=self.start_s + start / self.sample_rate_hz, **changes)


@dataclass(frozen=True, eq=False)
class Records:
    """The records read from one or more files, in file (and step) order.

    Attributes
    ----------
    records : tuple of Record
    warnings : tuple of str
        What the reader discarded or noticed, each naming the file (and line).
    """

    records: tuple[Record, ...]
    warnings: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.records)

    def __iter__(self):
        return iter(self.records)

    def __getitem__(self, index) -> Record:
        return self.records[index]

    def __add__(self, other: Records) -> Records:
        return Records(self.records + other.records, self.warnings + other.warnings)
