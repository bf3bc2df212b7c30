"""The file readers of identification: CSV tables with units in the header (measurement
files, :mod:`.data`; harmonics tables, :mod:`.observations`) and TOML with checked keys
(candidates, :mod:`.candidates`; manifests, :mod:`.manifest`).  Every error is one
:class:`~piezobeam.errors.DataError` ``FILE:LINE: FIELD: ...`` or ``FILE: TABLE[i].KEY: ...``.
"""

from __future__ import annotations

import csv
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from .._textfiles import read_text
from ..errors import DataError, PiezobeamError

__all__ = ["Table", "parse_table", "unit_factor", "read_toml", "tables", "check_keys"]

#: Quantity column -> (kind of :mod:`piezobeam.system.units`, its SI unit).
QUANTITIES = {"voltage": ("voltage", "V"), "frequency": ("frequency", "Hz"),
              "amplitude": ("length", "m"), "point": ("length", "m")}


def unit_factor(unit: str, quantity: str) -> float:
    """The factor to SI of ``unit`` (``mm``, ``kHz``, ``rad/s`` ... as in a column name, read by
    :func:`piezobeam.system.units.unit_factor`; rad/s becomes Hz) for a ``quantity`` column
    (voltage, frequency, amplitude, point); PiezobeamError for an unknown unit or one of
    another dimension (a :class:`Table` adds the file and line).

    >>> unit_factor("mm", "amplitude")
    0.001
    """
    from ..system import units

    kind, target = QUANTITIES[quantity]
    try:
        return units.unit_factor(unit, kind)
    except units.DimensionError:
        raise PiezobeamError(f"unit {unit!r} cannot express {quantity} "
                             f"(expected something convertible to {target})") from None
    except ValueError as err:
        raise PiezobeamError(f"unknown unit {unit!r} ({err})") from None


@dataclass(frozen=True)
class Table:
    """A CSV table: its ``source`` (named in errors), the header's ``names`` (stripped) at
    ``header_line``, and the data ``rows`` as (line, fields).
    """

    source: str
    header_line: int
    names: tuple[str, ...]
    rows: tuple[tuple[int, list[str]], ...]

    def error(self, line: int, message: str) -> DataError:
        """``FILE:LINE: message``."""
        return DataError(f"{self.source}:{line}: {message}")

    def unit(self, column: str, unit: str, quantity: str) -> float:
        """The factor to SI of the ``unit`` of ``column`` (:func:`unit_factor`); DataError
        naming the file, the header line and the column."""
        try:
            return unit_factor(unit, quantity)
        except PiezobeamError as err:
            raise self.error(self.header_line, f"column {column!r}: {err}") from None

    def missing(self, quantities, note: str = "") -> DataError:
        """The error of a header without the ``QUANTITY_UNIT`` columns named."""
        return self.error(self.header_line, f"missing column(s) {', '.join(q + '_UNIT' for q in quantities)}{note}")

    def number(self, line: int, field: str, text: str) -> float:
        """``text`` of ``field`` in the row at ``line`` as a float; DataError if it is none."""
        try:
            return float(text)
        except ValueError:
            raise self.error(line, f"{field}: not a number: {text!r}") from None


def parse_table(text: str, source: str = "<string>") -> Table:
    """The header and data rows of a CSV ``text``; DataError for a file without a header or
    without data rows.

    >>> parse_table("# run 1\\nvoltage_V,amplitude_mm\\n10,0.5\\n").rows
    ((3, ['10', '0.5']),)
    """
    lines = [(i, line) for i, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        last = max(1, len(text.splitlines()))
        raise DataError(f"{source}:{last}: empty file: expected a header line and data rows")
    header_line, header = lines[0]
    if len(lines) == 1:
        raise DataError(f"{source}:{header_line}: no data rows after the header")
    names = tuple(n.strip() for n in next(csv.reader([header])))
    return Table(source, header_line, names, tuple((i, next(csv.reader([line]))) for i, line in lines[1:]))


def read_toml(path, sections: Mapping[str, str]) -> dict:
    """The document of the TOML file ``path``, whose top-level keys are among ``sections``
    (name -> how it is written, ``"[[candidate]]"``); DataError naming the file.
    """
    try:
        doc = tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as err:
        raise DataError(f"{path}: not valid TOML: {err}") from None
    unknown = sorted(set(doc) - set(sections))
    if unknown:
        raise DataError(f"{path}: unknown section(s) {', '.join(unknown)}; expected {', '.join(sections.values())}")
    for name, value in doc.items():
        if not isinstance(value, list if sections[name].startswith("[[") else dict):
            raise DataError(f"{path}: {name}: expected a section {sections[name]}")
    return doc


def tables(path, doc: dict, name: str) -> list[dict]:
    """The ``[[name]]`` tables of ``doc``; DataError if there are none."""
    found = doc.get(name, [])
    if not found or not all(isinstance(t, dict) for t in found):
        raise DataError(f"{path}: no [[{name}]] tables")
    return found


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _integer(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _list(test: Callable, size: int | None = None) -> Callable:
    return lambda v: isinstance(v, list) and size in (None, len(v)) and all(map(test, v))


#: What a key may hold (the words of the error) -> the test of a value.
TYPES: dict[str, Callable] = {
    "a string": lambda v: isinstance(v, str),
    "true or false": lambda v: isinstance(v, bool),
    "an integer": _integer,
    "a number": _number,
    "a list of numbers": _list(_number),
    "a list of names": _list(lambda v: isinstance(v, str) or _integer(v)),
    "an integer or a list of integers": lambda v: _integer(v) or _list(_integer)(v),
    "[lowest, highest]": _list(_number, 2),
    "[value, standard error]": _list(_number, 2),
    "a list of tables": _list(lambda v: isinstance(v, dict)),
}


def check_keys(where: str, table, keys: Mapping[str, str], required=()) -> dict:
    """``table`` with its keys checked against ``keys`` (key -> one of :data:`TYPES`): an
    unknown key, a ``required`` one missing, or a value of another type is a DataError
    ``WHERE: unknown key(s) ...`` or ``WHERE.KEY: ...``.
    """
    if not isinstance(table, dict):
        raise DataError(f"{where}: expected a table, got {table!r}")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise DataError(f"{where}: unknown key(s) {', '.join(unknown)}; expected {', '.join(keys)}")
    for key in required:
        if key not in table:
            raise DataError(f"{where}.{key}: missing")
    for key, value in table.items():
        if not TYPES[keys[key]](value):
            raise DataError(f"{where}.{key}: expected {keys[key]}, got {value!r}")
    return table
