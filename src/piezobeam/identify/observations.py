"""Harmonic observations: the table ``piezobeam harmonics`` writes, as data with their noise.

One row is one steady state: U0, Omega, the point, and the harmonics 0..H of w with their
standard errors (docs/records.md), X_k = A_k exp(i phi_k) of w(t') ~ X_0 + sum Re(X_k
exp(i k Omega t')).  A fit uses of a row (``record``, names of :data:`.candidates.RECORDS`)
``amplitude`` |X_1|, ``phase`` (then X_1 as two components), ``mean`` X_0, ``2`` and ``3``
(both components with the phase, else the amplitude), each weighted by its standard error.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .._textfiles import read_text
from ..errors import DataError
from .candidates import RECORDS
from .readers import Table, parse_table

__all__ = ["HarmonicData", "read_harmonics", "parse_harmonics", "readonly"]

_COLUMN = re.compile(r"^(amplitude|mean|phase)(\d*)(_se)?_(.+)$")
_ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}


def readonly(a, dtype=float) -> np.ndarray:
    """A read-only copy of ``a`` (the arrays of frozen results)."""
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class HarmonicData:
    """Measured steady-state harmonics of w, one row per record: U0 (V), f (Hz), x (m), shape
    (n,); |X_k| (m, index 0 the signed mean) and phi_k (rad) with standard errors, shape
    (n, H+1), NaN where not measured; the ``source`` and its ``lines``.
    """

    voltage: np.ndarray
    frequency_hz: np.ndarray
    point: np.ndarray
    amplitude: np.ndarray
    amplitude_se: np.ndarray
    phase: np.ndarray
    phase_se: np.ndarray
    source: str
    lines: np.ndarray

    def __post_init__(self):
        for name in ("voltage", "frequency_hz", "point", "lines"):
            object.__setattr__(self, name, readonly(getattr(self, name), int if name == "lines" else float))
        for name in ("amplitude", "amplitude_se", "phase", "phase_se"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    def __len__(self) -> int:
        return self.voltage.size

    @property
    def harmonics(self) -> int:
        """H, the highest harmonic of the table."""
        return self.amplitude.shape[1] - 1

    @property
    def available(self) -> tuple:
        """The records (:data:`RECORDS`) every row holds."""
        ok = lambda a, s, k: bool(np.all(np.isfinite(a[:, k]) & np.isfinite(s[:, k])))  # noqa: E731
        out = ["amplitude"] if ok(self.amplitude, self.amplitude_se, 1) else []
        if ok(self.phase, self.phase_se, 1):
            out.append("phase")
        if ok(self.amplitude, self.amplitude_se, 0):
            out.append("mean")
        out += [str(k) for k in (2, 3) if k <= self.harmonics and ok(self.amplitude, self.amplitude_se, k)]
        return tuple(out)

    def check_record(self, record) -> tuple:
        """``record`` checked against what the table holds (default: all of it)."""
        have = self.available
        if record is None:
            return have
        record = tuple(str(r) for r in record)
        for r in record:
            if r not in RECORDS:
                raise DataError(f"{self.source}: record: unknown {r!r}; expected some of {', '.join(RECORDS)}")
            if r not in have:
                why = ("no phases (no drive channel, or phases not asked for)" if r == "phase" else
                       "no mean (a velocity or acceleration record)" if r == "mean" else f"no {r} column")
                raise DataError(f"{self.source}: record: {r!r} asked for, but the table has {why}")
        if "amplitude" not in record:
            record = ("amplitude",) + record
        return record


def read_harmonics(path) -> HarmonicData:
    """Read the harmonics CSV that ``piezobeam harmonics`` writes (docs/records.md); DataError
    naming the file and line.
    """
    return parse_harmonics(read_text(path), str(path))


def parse_harmonics(text: str, source: str = "<string>") -> HarmonicData:
    """Parse the text of a harmonics table; ``source`` names it in errors."""
    table = parse_table(text, source)
    cols = _columns(table)
    H = max(k for (_, k, _) in cols if k is not None)
    rows = [_row(table, line, fields, cols, H) for line, fields in table.rows]
    U, f, x, a, a_se, phi, phi_se = (np.array(c) for c in zip(*rows))
    return HarmonicData(U, f, x, a, a_se, phi, phi_se, source, np.array([line for line, _ in table.rows]))


def _columns(table: Table) -> dict:
    """(what, harmonic, is_se) -> (index, factor to SI)."""
    cols: dict[tuple, tuple[int, float]] = {}
    for i, name in enumerate(table.names):
        head, sep, unit = name.partition("_")
        if head.lower() in ("voltage", "frequency", "point") and sep:
            cols[(head.lower(), None, False)] = (i, table.unit(name, unit, head.lower()))
            continue
        m = _COLUMN.match(name)
        if not m:
            continue
        what, k, se, unit = m.groups()
        k = 0 if what == "mean" else int(k or 1)
        if what == "phase":
            if unit not in _ANGLE:
                raise table.error(table.header_line, f"column {name!r}: a phase in rad or deg")
            factor = _ANGLE[unit]
        else:
            factor = table.unit(name, unit, "amplitude")
        cols[(what if what != "mean" else "amplitude", k, bool(se))] = (i, factor)
    missing = [q for q in ("voltage", "frequency", "point", "amplitude")
               if (q, None if q != "amplitude" else 1, False) not in cols]
    if missing:
        raise table.missing(missing, " of a harmonics table (written by 'piezobeam harmonics')")
    return cols


def _row(table: Table, line: int, fields: list[str], cols: dict, H: int):
    def value(key, default=math.nan):
        if key not in cols:
            return default
        i, factor = cols[key]
        text = fields[i].strip() if i < len(fields) else ""
        if text == "":
            return math.nan
        v = table.number(line, key[0], text)
        if math.isinf(v) or (v < 0 and (key[2] or key[0] in ("voltage", "frequency"))):
            raise table.error(line, f"{key[0]}{'' if key[1] is None else key[1]}"
                              f"{' standard error' if key[2] else ''}: invalid value {text}")
        return v * factor

    U, f, x = (value((q, None, False)) for q in ("voltage", "frequency", "point"))
    if not (math.isfinite(U) and math.isfinite(f) and f > 0 and math.isfinite(x)):
        raise table.error(line, "voltage, frequency (> 0) and point are needed in every row")
    a = [value(("amplitude", k, False)) for k in range(H + 1)]
    if any(v < 0 for v in a[1:]):
        raise table.error(line, f"amplitude{1 + [v < 0 for v in a[1:]].index(True)}: must not be negative")
    sa = [value(("amplitude", k, True)) for k in range(H + 1)]
    p = [math.nan] + [value(("phase", k, False)) for k in range(1, H + 1)]
    sp = [math.nan] + [value(("phase", k, True)) for k in range(1, H + 1)]
    return U, f, x, a, sa, p, sp
