"""Time records in CSV files (docs/records.md).

::

    # sample_rate = 10 kHz        <- header lines '# key = value', values with units
    # frequency = 15.58 Hz
    # voltage = 100 V
    # point = 370 mm
    time_s,velocity_mm/s,drive_V
    0.0000,0.000,0.0
    ...

Columns are named ``NAME_UNIT``, ``NAME (UNIT)`` or ``NAME [UNIT]``: ``time``, one of
``displacement``, ``velocity``, ``acceleration`` (the measured quantity; with several,
``# quantity = ...`` picks one), and ``drive`` (or ``voltage``), the drive channel.  Other
columns are ignored.  An empty or ``nan`` field is a missing sample (dropped from the fit,
with a warning); any other unreadable field is an error naming the line.
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np

from .._textfiles import read_text, write_text
from ..errors import DataError
from .raw import COLUMN_KINDS, HEADER_KEYS, RawRecord, assemble, column_unit_factor
from .record import Record

__all__ = ["read_csv", "parse_csv", "write_record"]

_KEY = re.compile(r"^\s*#\s*([A-Za-z_][A-Za-z0-9_ ]*?)\s*=\s*(.*?)\s*$")
_NAME = re.compile(r"^\s*([A-Za-z]+)\s*(?:[_ ]\s*(.+?)|\((.+)\)|\[(.+)\])?\s*$")
_MISSING = {"", "nan", "NaN", "NAN", "na", "NA"}


def read_csv(path) -> list[Record]:
    """Read a CSV time record; a stepped record gives one Record per step."""
    return parse_csv(read_text(path), str(path))


def parse_csv(text: str, source: str = "<string>") -> list[Record]:
    """Parse the text of a CSV time record; ``source`` names it in messages."""
    lines = text.splitlines()
    headers: dict[str, tuple[str, int]] = {}
    steps: list[tuple[str, int]] = []
    notes: list[str] = []
    header_at = None
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            _header_line(stripped, number, source, headers, steps, notes)
            continue
        header_at = number
        break
    if header_at is None:
        raise DataError(f"{source}:{max(1, len(lines))}: no column header and no samples")
    names = [n.strip() for n in lines[header_at - 1].split(",")]
    columns = _columns(names, source, header_at)
    data_lines = [i for i in range(header_at, len(lines))
                  if lines[i].strip() and not lines[i].lstrip().startswith("#")]
    if len(data_lines) < 2:
        raise DataError(f"{source}:{header_at}: fewer than two samples after the header")
    table = _table([lines[i] for i in data_lines], np.array(data_lines) + 1, len(names), source)
    quantity, unit = _quantity(columns, headers, source, header_at)
    numbers = np.array(data_lines) + 1
    response = _channel(table, columns[quantity], numbers, source, quantity, notes, missing_ok=True)
    time = _channel(table, columns["time"], numbers, source, "time") if "time" in columns else None
    drive = None
    if "drive" in columns:
        drive = _channel(table, columns["drive"], numbers, source, "drive", notes, missing_ok=True)
    raw = RawRecord(source=source, quantity=quantity, response=response, unit=unit, lines=numbers,
                    headers=headers, steps=steps, time=time, drive=drive, notes=notes)
    return assemble(raw)


def _header_line(line, number, source, headers, steps, notes) -> None:
    match = _KEY.match(line)
    if match is None:
        return  # a plain comment
    key, value = match.group(1).strip().lower().replace(" ", "_"), match.group(2)
    if key not in HEADER_KEYS:
        if " " not in match.group(1).strip():
            notes.append(f"{source}:{number}: unknown header key {key!r} ignored "
                         f"(known: {', '.join(HEADER_KEYS)})")
        return
    if key == "step":
        steps.append((value, number))
    elif key in headers:
        raise DataError(f"{source}:{number}: {key} given twice (first on line {headers[key][1]})")
    else:
        headers[key] = (value, number)


def _columns(names, source, line) -> dict:
    """``{name: (index, SI factor, unit text)}`` of the recognised columns."""
    columns = {}
    for index, raw in enumerate(names):
        match = _NAME.match(raw)
        if match is None:
            continue
        name = match.group(1).lower()
        unit = next((g for g in match.groups()[1:] if g), None)
        if name == "voltage":
            name = "drive"
        if name not in COLUMN_KINDS:
            continue
        if unit is None:
            raise DataError(f"{source}:{line}: column {raw!r} needs a unit, e.g. {name}_"
                            f"{ {'time': 's', 'drive': 'V', 'displacement': 'mm'}.get(name, 'mm/s')}")
        if name in columns:
            raise DataError(f"{source}:{line}: more than one {name} column")
        factor = column_unit_factor(unit.strip(), COLUMN_KINDS[name], f"{source}:{line}", raw)
        columns[name] = (index, factor, unit.strip())
    return columns


def _quantity(columns, headers, source, line) -> tuple[str, str]:
    measured = [q for q in ("displacement", "velocity", "acceleration") if q in columns]
    if "quantity" in headers:
        text, place = headers["quantity"]
        chosen = text.strip().lower()
        if chosen not in measured:
            raise DataError(f"{source}:{place}: quantity = {text}: no such column "
                            f"(columns: {', '.join(measured) or 'none'})")
    elif len(measured) == 1:
        chosen = measured[0]
    elif not measured:
        raise DataError(f"{source}:{line}: no measured column: expected displacement_UNIT, velocity_UNIT "
                        "or acceleration_UNIT")
    else:
        raise DataError(f"{source}:{line}: columns {', '.join(measured)}: choose one with "
                        "'# quantity = NAME'")
    unit = columns[chosen][2] if chosen == "displacement" else "mm"
    return chosen, unit


def _table(rows, numbers, width, source) -> np.ndarray:
    """The numeric table, shape (n, width); fast parser first, a line-by-line one for messages."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            table = np.loadtxt(io.StringIO("\n".join(rows)), delimiter=",", ndmin=2)
        if table.shape[1] == width:
            return table
    except ValueError:
        pass
    table = np.full((len(rows), width), np.nan)
    for r, (row, number) in enumerate(zip(rows, numbers)):
        fields = row.split(",")
        if len(fields) != width:
            raise DataError(f"{source}:{number}: {len(fields)} fields, the header names {width} columns")
        for c, text in enumerate(fields):
            text = text.strip()
            if text in _MISSING:
                continue
            try:
                table[r, c] = float(text)
            except ValueError:
                raise DataError(f"{source}:{number}: field {c + 1}: not a number: {text!r}") from None
    return table


def _channel(table, column, numbers, source, name, notes=None, missing_ok=False) -> np.ndarray:
    index, factor, _ = column
    values = table[:, index] * factor
    inf = np.flatnonzero(np.isinf(values))
    if inf.size:
        raise DataError(f"{source}:{numbers[inf[0]]}: {name}: expected a finite number")
    nan = np.flatnonzero(np.isnan(values))
    if nan.size:
        if not missing_ok:
            raise DataError(f"{source}:{numbers[nan[0]]}: {name}: missing value")
        shown = ", ".join(str(n) for n in numbers[nan[:5]]) + (" ..." if nan.size > 5 else "")
        notes.append(f"{source}: {nan.size} missing {name} sample(s) (NaN or empty) dropped from the fit: "
                     f"line(s) {shown}")
    return values


def write_record(path, record: Record, unit: str | None = None, digits: int = 10) -> str:
    """Write a record as a CSV time record that :func:`read_csv` reads back.

    Header lines carry the frequency, voltage, point, curve, kind and mode that are known;
    the columns are ``time_s``, the measured quantity and, if there is one, ``drive_V``.

    Parameters
    ----------
    path : str, Path or None
        Destination; None only returns the text.
    record : Record
    unit : str, optional
        Unit of the measured column (default SI: m, m/s or m/s^2).
    digits : int
        Significant digits written.

    Returns
    -------
    str
    """
    from .record import QUANTITIES

    unit = unit or QUANTITIES[record.quantity][1]
    factor = 1.0 / column_unit_factor(unit, COLUMN_KINDS[record.quantity], "unit", record.quantity)
    lines = [f"# frequency = {record.frequency_hz!r} Hz"]
    for key, value, u in (("voltage", record.voltage, "V"), ("point", record.point, "m")):
        if np.isfinite(value):
            lines.append(f"# {key} = {value!r} {u}")
    lines += [f"# {key} = {value}" for key, value in
              (("curve", record.label), ("kind", record.kind), ("mode", record.mode)) if value]
    names = ["time_s", f"{record.quantity}_{unit}"] + (["drive_V"] if record.drive is not None else [])
    cols = [record.time, record.response * factor] + ([record.drive] if record.drive is not None else [])
    buf = io.StringIO()
    buf.write("\n".join(lines + [",".join(names)]) + "\n")
    np.savetxt(buf, np.column_stack(cols), delimiter=",", fmt=f"%.{digits}g")
    text = buf.getvalue()
    if path is not None:
        write_text(path, text)
    return text
