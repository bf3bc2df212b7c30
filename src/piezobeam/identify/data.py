"""Measurement files: CSV tables of steady amplitudes, with units in the header.

One row is one measured steady state: the voltage amplitude U0, the excitation frequency,
the amplitude of the fundamental harmonic of the deflection and the point it was measured
at.  Quantity columns are named ``NAME_UNIT`` (``voltage_V``, ``frequency_Hz``,
``amplitude_mm``, ``point_cm``, ``amplitude_um`` ...); the unit is read by
:mod:`piezobeam.system.units` (:mod:`.readers`).  Optional
text columns: ``curve`` (a label grouping rows into curves), ``kind`` (``amplitude``,
``backbone`` or ``sweep``) and ``mode`` (1-based).  Lines starting with ``#`` are comments.
Every error is a :class:`~piezobeam.errors.DataError` naming the file and the line
(docs/identification.md).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .._textfiles import read_text, write_text
from ..errors import DataError, PiezobeamError
from .kinds import CURVE_KINDS, CurveKind, curve_kind
from .readers import QUANTITIES, Table, parse_table, unit_factor

__all__ = ["Curve", "KINDS", "read_csv", "read_measurements", "write_csv", "unit_factor"]

#: Curve kinds: amplitude against voltage at a fixed frequency, the peak amplitude of the
#: resonance against voltage (``frequency_Hz`` is the frequency of the peak), and a
#: frequency sweep at a fixed voltage (:mod:`piezobeam.identify.kinds`).
KINDS = tuple(CURVE_KINDS)
_KIND_ALIASES = {
    "amplitude": "amplitude", "voltage": "amplitude", "amplitude_vs_voltage": "amplitude",
    "backbone": "backbone", "peak": "backbone", "resonance": "backbone",
    "sweep": "sweep", "frequency": "sweep", "frequency_response": "sweep",
}
# column -> smallest non-zero and largest SI value: below, a number underflows in the fit's
# polynomials; beyond, it is a typing error and overflows
_RANGE = {"voltage": (1e-12, 1e7), "frequency": (1e-6, 1e10), "amplitude": (1e-15, 1e3), "point": (0.0, 1e4)}
_TEXT = ("curve", "kind", "mode")


@dataclass(frozen=True, eq=False)
class Curve:
    """One measured curve: steady amplitudes at a point against voltage or frequency.

    Attributes
    ----------
    kind : {'amplitude', 'backbone', 'sweep'}
    voltage, frequency_hz, amplitude, point : ndarray, shape (n,)
        U0 (V); the excitation frequency (for a backbone that of the peak, Hz); the amplitude
        of the fundamental harmonic of w (m) at the point x (m).
    mode : int or None
        1-based mode of the curve; None: the mode nearest in frequency.
    label, source : str
        A label; the file name (or ``<synthetic>``).
    lines : ndarray of int, shape (n,)
        Line of each row in ``source``.
    """

    kind: str
    voltage: np.ndarray
    frequency_hz: np.ndarray
    amplitude: np.ndarray
    point: np.ndarray
    mode: int | None = None
    label: str = ""
    source: str = "<synthetic>"
    lines: Any = None

    def __post_init__(self):
        if curve_kind(self.kind) is None:
            raise PiezobeamError(f"kind: unknown curve kind {self.kind!r}; expected one of {', '.join(KINDS)}")
        n = np.size(self.amplitude)
        for name in ("voltage", "frequency_hz", "amplitude", "point"):
            value = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (n,)).copy()
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        if self.lines is None:
            object.__setattr__(self, "lines", np.arange(1, n + 1))

    def __len__(self) -> int:
        return self.amplitude.size

    @property
    def omega(self) -> np.ndarray:
        """Excitation circular frequency Omega = 2 pi f, rad/s, shape (n,)."""
        return 2.0 * np.pi * self.frequency_hz

    @property
    def curve_kind(self) -> CurveKind:
        """The :class:`~piezobeam.identify.kinds.CurveKind` named by ``kind``."""
        return CURVE_KINDS[self.kind]

    @property
    def abscissa(self) -> tuple[np.ndarray, str]:
        """The swept quantity and its axis label (frequency for a sweep, else voltage)."""
        return self.curve_kind.abscissa(self)

    @property
    def name(self) -> str:
        """A readable name: the label, or kind, mode and source."""
        if self.label:
            return self.label
        mode = f" mode {self.mode}" if self.mode else ""
        return f"{self.kind}{mode} ({Path(self.source).name})"

    def table(self) -> dict:
        """The curve as columns (SI), e.g. for ``pandas.DataFrame(curve.table())``."""
        return {"curve": [self.label] * len(self), "kind": [self.kind] * len(self),
                "mode": [self.mode] * len(self), "voltage_V": self.voltage,
                "frequency_Hz": self.frequency_hz, "amplitude_m": self.amplitude, "point_m": self.point}

    def with_amplitude(self, amplitude) -> Curve:
        """The same curve with other amplitudes (m)."""
        return replace(self, amplitude=np.asarray(amplitude, dtype=float))


def read_measurements(*paths, point: float | None = None) -> tuple[Curve, ...]:
    """The curves of one or more measurement files, in file order (``point``, m: for files
    without a ``point_*`` column); DataError naming the file and line of the first problem.
    """
    if not paths:
        raise DataError("no measurement files given")
    return tuple(c for p in paths for c in read_csv(p, point=point))


def read_csv(path, point: float | None = None) -> tuple[Curve, ...]:
    """Read a measurement file (module docstring); see :func:`read_measurements`."""
    return parse_csv(read_text(path), str(path), point=point)


def parse_csv(text: str, source: str = "<string>", point: float | None = None) -> tuple[Curve, ...]:
    """Parse the text of a measurement file; ``source`` names it in errors."""
    table = parse_table(text, source)
    columns = _header(table, point)
    return _curves([_row(table, line, fields, columns) for line, fields in table.rows], source, point)


def _header(table: Table, point) -> dict[str, tuple[int, float]]:
    """quantity -> (index, factor to SI)."""
    columns: dict[str, tuple[int, float]] = {}
    for index, name in enumerate(table.names):
        quantity, _, unit = name.partition("_")
        quantity = quantity.lower()
        if name.lower() in _TEXT:
            quantity, factor = name.lower(), 1.0
        elif quantity in QUANTITIES:
            if not unit:
                si = QUANTITIES[quantity][1]
                raise table.error(table.header_line, f"column {name!r} needs a unit, e.g. "
                                  f"{quantity}_{'mm' if si == 'm' else si}")
            factor = table.unit(name, unit, quantity)
        else:
            continue  # extra columns (notes, phase ...) are ignored
        if quantity in columns:
            raise table.error(table.header_line, f"more than one {quantity} column")
        columns[quantity] = (index, factor)
    required = ["voltage", "frequency", "amplitude"] + (["point"] if point is None else [])
    missing = [q for q in required if q not in columns]
    if missing:
        hint = " (or give the point as an option)" if "point" in missing else ""
        raise table.missing(missing, f"{hint}; header is {', '.join(table.names)}")
    return columns


def _row(table: Table, line: int, fields: list[str], columns) -> dict:
    width, header_width = max(i for i, _ in columns.values()) + 1, len(table.names)
    if len(fields) < width:
        raise table.error(line, f"expected at least {width} fields, got {len(fields)}")
    if len(fields) > header_width and any(f.strip() for f in fields[header_width:]):
        raise table.error(line, f"{len(fields)} fields but the header (line {table.header_line}) "
                          f"names {header_width} columns: a value without a column (a stray comma, "
                          "or a column missing from the header?)")
    out: dict = {"line": line}
    for q, (index, factor) in columns.items():
        text = fields[index].strip()
        if q in ("curve", "kind"):
            out[q] = text
        elif q == "mode":
            out[q] = _mode(table, line, text)
        else:
            out[q] = _number(table, line, q, text, factor)
    if "kind" in out:
        out["kind"] = _kind(table, line, out["kind"])
    return out


def _number(table: Table, line: int, quantity: str, text: str, factor: float) -> float:
    value = table.number(line, quantity, text)
    if not math.isfinite(value):
        raise table.error(line, f"{quantity}: expected a finite number, got {text!r}")
    if value < 0:
        raise table.error(line, f"{quantity}: must not be negative, got {text}")
    if quantity == "frequency" and value == 0:
        raise table.error(line, f"frequency: must be positive, got {text}")
    si = value * factor
    unit, (smallest, largest) = QUANTITIES[quantity][1], _RANGE[quantity]
    if si > largest:
        raise table.error(line, f"{quantity}: {text} is beyond any measurement (more than {largest:g} {unit})")
    if 0 < si < smallest:
        raise table.error(line, f"{quantity}: {text} is below any measurement (0 or at least {smallest:g} {unit})")
    return si


def _mode(table: Table, line: int, text: str) -> int | None:
    if text == "":
        return None
    try:
        mode = int(text)
    except ValueError:
        raise table.error(line, f"mode: expected a positive integer, got {text!r}") from None
    if mode < 1:
        raise table.error(line, f"mode: expected a positive integer (1 = first mode), got {text}")
    return mode


def _kind(table: Table, line: int, text: str) -> str:
    key = text.strip().lower().replace("-", "_").replace(" ", "_")
    if key == "":
        return ""
    if key not in _KIND_ALIASES:
        raise table.error(line, f"kind: unknown curve kind {text!r}; expected one of {', '.join(KINDS)}")
    return _KIND_ALIASES[key]


def _curves(table, source, point) -> tuple[Curve, ...]:
    groups: dict[tuple, list] = {}
    for row in table:
        key: tuple = (row.get("curve", ""), row.get("kind", ""), row.get("mode"))
        if "curve" in row:
            key = (row["curve"],)
        groups.setdefault(key, []).append(row)
    return tuple(_curve(rows, source, point) for rows in groups.values())


def _curve(rows, source, point) -> Curve:
    first = rows[0]["line"]
    for field in ("kind", "mode"):
        values = {r.get(field) for r in rows}
        if len(values) > 1:
            bad = next(r for r in rows if r.get(field) != rows[0].get(field))
            raise DataError(f"{source}:{bad['line']}: {field} differs within curve "
                            f"{rows[0].get('curve', '')!r} (started line {first})")
    col = lambda q: np.array([r[q] for r in rows], dtype=float)  # noqa: E731
    voltage, frequency = col("voltage"), col("frequency")
    kind = rows[0].get("kind") or _infer_kind(voltage, frequency, source, first)
    return Curve(
        kind=kind, voltage=voltage, frequency_hz=frequency, amplitude=col("amplitude"),
        point=col("point") if "point" in rows[0] else np.full(len(rows), float(point)),
        mode=rows[0].get("mode"), label=rows[0].get("curve", ""), source=source,
        lines=np.array([r["line"] for r in rows]),
    )


def _infer_kind(voltage, frequency, source, line) -> str:
    varies = lambda a: np.ptp(a) > 1e-9 * max(np.max(np.abs(a)), 1e-300)  # noqa: E731
    if varies(frequency) and varies(voltage):
        raise DataError(f"{source}:{line}: both voltage and frequency vary within the curve; "
                        "add a kind column (amplitude, backbone or sweep)")
    return "sweep" if varies(frequency) else "amplitude"


def write_csv(path, curves, amplitude_unit: str = "mm", point_unit: str = "mm",
              comment: str | None = None) -> str:
    """Write curves to a measurement file that :func:`read_csv` reads back, amplitude and point
    in the given length units, ``comment`` as ``#`` lines above the header; returns the text
    (``path`` None: only returns it).
    """
    if isinstance(curves, Curve):
        curves = (curves,)
    fa, fp = (1.0 / option_unit_factor(u, q, name) for u, q, name in
              ((amplitude_unit, "amplitude", "amplitude_unit"), (point_unit, "point", "point_unit")))
    buf = io.StringIO()
    for line in (comment or "").splitlines():
        buf.write(f"# {line}\n")
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["curve", "kind", "mode", "voltage_V", "frequency_Hz",
                     f"amplitude_{amplitude_unit}", f"point_{point_unit}"])
    for i, c in enumerate(curves):
        label = c.label or f"curve{i + 1}"
        for u, f, a, x in zip(c.voltage, c.frequency_hz, c.amplitude, c.point):
            writer.writerow([label, c.kind, "" if c.mode is None else c.mode,
                             repr(float(u)), repr(float(f)), repr(float(a * fa)), repr(float(x * fp))])
    text = buf.getvalue()
    if path is not None:
        write_text(path, text)
    return text


def option_unit_factor(unit, quantity, name) -> float:
    try:
        return unit_factor(str(unit), quantity)
    except PiezobeamError as err:
        raise PiezobeamError(f"{name}: {err}") from None
