"""From the contents of a record file (CSV or HDF5) to checked :class:`Record` objects.

Both readers hand over a :class:`RawRecord`: header values as text with where they were
written, and the sampled columns in SI.  Here the sample rate is settled (header and time
column must agree), the header values are converted with the project's unit reader
(:func:`piezobeam.system.units.to_si`) and the record is split into its excitation steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import DataError
from ..system.units import to_si
from .record import QUANTITIES, Record
from .steps import Step, steps_from_drive

__all__ = ["RawRecord", "HEADER_KEYS", "assemble", "column_unit_factor"]

#: Header keys -> the kind of quantity they hold (None: text).
HEADER_KEYS: dict[str, str | None] = {"sample_rate": "frequency", "frequency": "frequency", "voltage": "voltage",
               "point": "length", "start_time": "time", "quantity": None, "curve": None,
               "kind": None, "mode": None, "step": None}
#: Column names -> the kind of their unit (``drive`` and ``voltage`` name the drive channel).
COLUMN_KINDS = {"time": "time", "displacement": "length", "velocity": "velocity",
                "acceleration": "acceleration", "drive": "voltage", "voltage": "voltage"}
# The time column may deviate from uniform sampling by this fraction of a sample interval,
# and a stated sample rate from the time column's by this relative amount.
_JITTER = 0.25
_RATE_TOL = 1e-3


@dataclass
class RawRecord:
    """What a reader found: header texts with their place, columns in SI.

    ``headers`` maps a key of :data:`HEADER_KEYS` to ``(text, place)``, ``steps`` holds
    ``(text, place)`` of every ``step`` line; ``place`` is the line number (CSV) or a
    description (HDF5).  ``lines`` gives the line (or index) of each sample.
    """

    source: str
    quantity: str
    response: np.ndarray
    unit: str
    lines: np.ndarray
    headers: dict = field(default_factory=dict)
    steps: list = field(default_factory=list)
    time: np.ndarray | None = None
    drive: np.ndarray | None = None
    notes: list = field(default_factory=list)

    def at(self, place) -> str:
        return f"{self.source}:{place}"


def column_unit_factor(unit: str, kind: str, where: str, column: str) -> float:
    """SI factor of a column's unit, read by :func:`~piezobeam.system.units.to_si`."""
    try:
        factor = to_si(f"1 {unit}", kind)
    except ValueError as err:
        raise DataError(f"{where}: column {column!r}: unit {unit!r}: {err}") from None
    if not (math.isfinite(factor) and factor > 0):
        raise DataError(f"{where}: column {column!r}: unit {unit!r} cannot express a {kind}")
    return factor


def _value(raw: RawRecord, key: str, *, positive: bool = False) -> float:
    text, place = raw.headers[key]
    kind = HEADER_KEYS[key]
    assert kind is not None, f"{key} is a text header"
    try:
        value = to_si(text, kind)
    except ValueError as err:
        raise DataError(f"{raw.at(place)}: {key}: {err}") from None
    if value < 0 or (positive and value == 0):
        sign = "positive" if positive else "non-negative"
        raise DataError(f"{raw.at(place)}: {key}: must be {sign}, got {text}")
    return value


def _optional(raw: RawRecord, key: str, *, positive: bool = False) -> float:
    return _value(raw, key, positive=positive) if key in raw.headers else float("nan")


def _sample_rate(raw: RawRecord) -> tuple[float, float]:
    """(sample rate Hz, time of the first sample s), from the header and/or the time column."""
    stated = _optional(raw, "sample_rate", positive=True)
    if raw.time is None:
        if math.isnan(stated):
            raise DataError(f"{raw.source}: no sample rate: give a time column (time_s) or a "
                            "header line '# sample_rate = 10 kHz'")
        start = _optional(raw, "start_time")
        return stated, 0.0 if math.isnan(start) else start
    t = raw.time
    if t.size < 2:
        raise DataError(f"{raw.at(raw.lines[0])}: a record needs at least two samples")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise DataError(f"{raw.at(raw.lines[bad[0]])}: time: expected a finite number")
    step = np.diff(t)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        raise DataError(f"{raw.at(raw.lines[i])}: time does not increase ({t[i - 1]:.10g} then {t[i]:.10g})")
    k = np.arange(t.size)
    slope, start = np.polyfit(k, t, 1)
    rate = float(1.0 / slope)
    if not math.isnan(stated) and abs(stated - rate) > _RATE_TOL * rate:
        text, place = raw.headers["sample_rate"]
        raise DataError(f"{raw.at(place)}: sample_rate = {text} contradicts the time column "
                        f"(lines {raw.lines[0]}-{raw.lines[-1]}: {rate:.6g} samples per second)")
    off = np.abs(t - (start + k * slope)) / slope
    if off.max() > _JITTER:
        i = int(np.argmax(off > _JITTER))
        raise DataError(f"{raw.at(raw.lines[i])}: time {t[i]:.10g} is off the uniform sampling of the record "
                        f"by {off[i]:.2g} sample intervals (at most {_JITTER} allowed; the extraction "
                        "needs uniform sampling)")
    return (stated if not math.isnan(stated) else rate), float(start)


def _text(raw: RawRecord, key: str) -> str:
    return raw.headers[key][0].strip() if key in raw.headers else ""


def _mode(raw: RawRecord) -> int | None:
    text = _text(raw, "mode")
    if not text:
        return None
    if not text.isdigit() or int(text) < 1:
        raise DataError(f"{raw.at(raw.headers['mode'][1])}: mode: expected a positive integer (1 = first mode), "
                        f"got {text!r}")
    return int(text)


def _header_steps(raw: RawRecord, rate: float, start: float) -> list[Step]:
    """Steps of ``# step = START, VOLTAGE, FREQUENCY`` lines (times from the record's start)."""
    steps: list[Step] = []
    for text, place in raw.steps:
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 3:
            raise DataError(f"{raw.at(place)}: step: expected 'START, VOLTAGE, FREQUENCY', "
                            f"e.g. '0 s, 10 V, 15.58 Hz', got {text!r}")
        try:
            t0, u0, f = (to_si(p, k) for p, k in zip(parts, ("time", "voltage", "frequency")))
        except ValueError as err:
            raise DataError(f"{raw.at(place)}: step: {err}") from None
        if f <= 0 or u0 < 0:
            raise DataError(f"{raw.at(place)}: step: frequency must be positive and voltage non-negative")
        index = int(math.ceil((t0 - start) * rate - 1e-9))
        if steps and index <= steps[-1].start:
            raise DataError(f"{raw.at(place)}: step: start times must increase")
        if not 0 <= index < raw.response.size:
            raise DataError(f"{raw.at(place)}: step: starts at {t0:g} s, outside the record "
                            f"({start:g} to {start + (raw.response.size - 1) / rate:g} s)")
        steps.append(Step(index, 0, f, u0))
    ends = [s.start for s in steps[1:]] + [raw.response.size]
    return [Step(s.start, e, s.frequency_hz, s.voltage) for s, e in zip(steps, ends)]


def assemble(raw: RawRecord) -> list[Record]:
    """Check a raw record and split it into its steps (module docstring)."""
    if raw.quantity not in QUANTITIES:
        raise DataError(f"{raw.source}: quantity {raw.quantity!r}: expected one of {', '.join(QUANTITIES)}")
    rate, start = _sample_rate(raw)
    common: dict[str, Any] = dict(quantity=raw.quantity, sample_rate_hz=rate, source=raw.source,
                                  label=_text(raw, "curve"), kind=_text(raw, "kind"), mode=_mode(raw),
                                  unit=raw.unit, point=_optional(raw, "point"))
    whole = Record(response=raw.response, start_s=start, frequency_hz=float("nan"), drive=raw.drive,
                   lines=raw.lines, notes=tuple(raw.notes), **common)
    if raw.steps:
        if "frequency" in raw.headers or "voltage" in raw.headers:
            place = raw.headers["frequency" if "frequency" in raw.headers else "voltage"][1]
            raise DataError(f"{raw.at(place)}: give either step lines or one frequency and voltage, not both")
        steps = _header_steps(raw, rate, start)
    elif "frequency" in raw.headers:
        steps = [Step(0, raw.response.size, _value(raw, "frequency", positive=True), _optional(raw, "voltage"))]
    elif raw.drive is not None:
        steps, notes = steps_from_drive(raw.drive, rate)
        if not steps:
            raise DataError(f"{whole.where()}: the drive channel shows no excitation cycles to find the "
                            "frequency from; give '# frequency = ... Hz'")
        whole = whole.slice(0, len(whole), notes=whole.notes + tuple(f"{raw.source}: {n}" for n in notes))
        if "voltage" in raw.headers and len(steps) == 1:
            steps = [Step(steps[0].start, steps[0].stop, steps[0].frequency_hz, _value(raw, "voltage"))]
    else:
        raise DataError(f"{raw.source}: no excitation frequency: give '# frequency = 15.58 Hz', step lines "
                        "'# step = START, VOLTAGE, FREQUENCY', or a drive column (drive_V)")
    numbered = len(steps) > 1
    return [whole.slice(s.start, s.stop, frequency_hz=s.frequency_hz, voltage=s.voltage,
                        step=i + 1 if numbered else None) for i, s in enumerate(steps)]
