"""Numbers with units: "400 mm", "66.7 GPa", "934.65 rpm", or a plain SI number.

A quantity is one decimal number followed by an optional unit expression: unit names
joined by ``*``, ``/`` or a space, with small integer powers (``**`` or ``^``) and
parentheses.  Nothing is evaluated: ``2**1000 mm`` or ``(10**10)**(10**10) mm`` is not a
number and is refused at once, and the unit names are looked up one by one in pint's
registry.

Frequencies are cyclic (Hz) inside piezobeam.  A unit that carries an angle (``rad/s``,
``rpm``, ``deg/s``, ``cycle/s``, ``revolution/min``) is read as an angular frequency and
divided by 2 pi per cycle; a unit without one (``Hz``, ``kHz``, ``1/s``) is read as cycles
per second.  :func:`to_si` is the one conversion the file reader, the measurement files and
the command-line options share.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

from ..errors import UnitError

__all__ = ["DIMENSIONS", "DimensionError", "to_si", "unit_factor", "MAX_TEXT"]

# Field kind -> the SI unit its value is expressed in.
DIMENSIONS = {
    "length": "m",
    "density": "kg/m**3",
    "pressure": "Pa",
    "d31": "m/V",
    "permittivity": "F/m",
    "electrostriction": "m**2/V**2",
    "viscosity": "Pa*s",
    "viscosity_rate3": "Pa*s**3",
    "rate": "1/s",
    "time": "s",
    "frequency": "Hz",
    "voltage": "V",
    "velocity": "m/s",
    "acceleration": "m/s**2",
    "dimensionless": "",
}

MAX_TEXT = 200          # longest quantity text read
_MAX_POWER = 12         # largest |power| of one unit in an expression
_MAX_DEPTH = 8          # deepest parentheses

_NUMBER = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:infinity|inf|nan))(?![\d.])",
                     re.IGNORECASE)
_TOKEN = re.compile(r"\s*(?:(?P<name>[^\W\d]\w*)|(?P<op>\*\*|\^|\*|/|\(|\))|(?P<int>[+-]?\d+))")


class DimensionError(UnitError):
    """A unit that is known but cannot express the quantity asked for (``kg`` for a length)."""


@lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


def to_si(value, kind: str) -> float:
    """Convert ``value`` (a number or a string with a unit) to SI for the given kind.

    Parameters
    ----------
    value : int, float or str
        ``400``, ``"400 mm"``, ``"97.876 rad/s"``; a string must start with a number.
    kind : str
        A key of :data:`DIMENSIONS`; ``"frequency"`` gives Hz (cycles per second), so that
        ``"6.283185 rad/s"`` is 1 Hz.

    Returns
    -------
    float

    Raises
    ------
    UnitError
        (a PiezobeamError and a ValueError) with a message suited to follow the field's name:
        not a number, unknown unit, wrong dimension, or not finite.

    Examples
    --------
    >>> to_si("400 mm", "length")
    0.4
    >>> round(to_si("934.65 rpm", "frequency"), 4)
    15.5775
    """
    if isinstance(value, bool):
        raise UnitError(f"expected a number, got {value!r}")
    if isinstance(value, int):
        if abs(value) > 1e300:
            raise UnitError(f"expected a finite number, got an integer of {len(str(abs(value)))} digits")
        result = float(value)
    elif isinstance(value, float):
        result = value
    elif isinstance(value, str):
        result = _parse(value.strip(), kind)
    else:
        raise UnitError(f"expected a number or a string with a unit, got {value!r}")
    if not math.isfinite(result):
        raise UnitError(f"expected a finite number, got {value!r}")
    return result


def unit_factor(unit: str, kind: str) -> float:
    """The factor converting a value in ``unit`` to the SI unit of ``kind``.

    Parameters
    ----------
    unit : str
        A unit expression as in :func:`to_si` (``"mm"``, ``"kHz"``, ``"rpm"``).
    kind : str
        A key of :data:`DIMENSIONS`.

    Returns
    -------
    float
        Positive and finite: value in SI = value in ``unit`` times this factor.

    Raises
    ------
    UnitError
        (a PiezobeamError and a ValueError) for an unknown unit, one of another dimension, or an unusable factor.

    Examples
    --------
    >>> unit_factor("kHz", "frequency")
    1000.0
    >>> round(unit_factor("rad/s", "frequency"), 6)
    0.159155
    """
    if not isinstance(unit, str) or len(unit) > MAX_TEXT:
        raise UnitError(f"cannot read {str(unit)[:40]!r} as a unit")
    factor = _factor(_units(unit.strip(), unit), kind, unit)
    if not (math.isfinite(factor) and factor > 0):
        raise UnitError(f"unit {unit!r} cannot be used: conversion factor {factor!r}")
    return factor


def _parse(text: str, kind: str) -> float:
    if len(text) > MAX_TEXT:
        raise UnitError(f"cannot read a {len(text)}-character text as a quantity (at most {MAX_TEXT})")
    match = _NUMBER.match(text)
    if match is None:
        raise UnitError(f"cannot read {text!r} as a quantity: expected a number first, e.g. '400 mm'")
    magnitude = float(match.group(1))
    rest = text[match.end():].strip()
    if not rest:
        return magnitude
    return magnitude * _factor(_units(rest, text), kind, text)


def _units(text: str, whole: str) -> dict:
    """``{unit name: power}`` of a unit expression, without evaluating anything."""
    tokens = _tokens(text, whole)
    units, pos = _expression(tokens, 0, whole, 0)
    if pos != len(tokens):
        raise UnitError(f"cannot read {whole!r} as a quantity: unexpected {tokens[pos][1]!r}")
    return units


def _tokens(text: str, whole: str) -> list[tuple[str, str]]:
    out, pos = [], 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None or match.end() == pos:
            if text[pos:].strip() == "":
                break
            raise UnitError(f"cannot read {whole!r} as a quantity: unexpected {text[pos:].strip()[:20]!r}")
        kind = match.lastgroup
        assert kind is not None  # every alternative of _TOKEN is a named group
        out.append((kind, match.group(kind)))
        pos = match.end()
    if not out:
        raise UnitError(f"cannot read {whole!r} as a quantity: no unit")
    return out


def _merge(a: dict, b: dict, sign: int, whole: str) -> dict:
    out = dict(a)
    for name, power in b.items():
        out[name] = out.get(name, 0) + sign * power
        if abs(out[name]) > _MAX_POWER:
            raise UnitError(f"cannot read {whole!r} as a quantity: power of {name!r} beyond {_MAX_POWER}")
    return {k: v for k, v in out.items() if v != 0}


def _expression(tokens, pos, whole, depth):
    units, pos = _factor_term(tokens, pos, whole, depth)
    while pos < len(tokens) and tokens[pos] != ("op", ")"):
        sign = 1
        if tokens[pos] in (("op", "*"), ("op", "/")):
            sign = -1 if tokens[pos][1] == "/" else 1
            pos += 1
        term, pos = _factor_term(tokens, pos, whole, depth)
        units = _merge(units, term, sign, whole)
    return units, pos


def _factor_term(tokens, pos, whole, depth):
    if pos >= len(tokens):
        raise UnitError(f"cannot read {whole!r} as a quantity: it ends in an operator")
    kind, text = tokens[pos]
    if kind == "name":
        units, pos = {text: 1}, pos + 1
    elif kind == "int" and text == "1":
        units, pos = {}, pos + 1
    elif (kind, text) == ("op", "("):
        if depth >= _MAX_DEPTH:
            raise UnitError(f"cannot read {whole!r} as a quantity: parentheses nested too deeply")
        units, pos = _expression(tokens, pos + 1, whole, depth + 1)
        if pos >= len(tokens) or tokens[pos] != ("op", ")"):
            raise UnitError(f"cannot read {whole!r} as a quantity: unbalanced parentheses")
        pos += 1
    else:
        raise UnitError(f"cannot read {whole!r} as a quantity: expected a unit name, got {text!r} "
                         "(write the number once, before the unit; no arithmetic)")
    if pos < len(tokens) and tokens[pos] in (("op", "**"), ("op", "^")):
        if pos + 1 >= len(tokens) or tokens[pos + 1][0] != "int":
            raise UnitError(f"cannot read {whole!r} as a quantity: a power must be a whole number")
        power = int(tokens[pos + 1][1])
        if abs(power) > _MAX_POWER:
            raise UnitError(f"cannot read {whole!r} as a quantity: power {power} beyond {_MAX_POWER}")
        units = _merge({}, units, power, whole) if power else {}
        pos += 2
    return units, pos


def _factor(units: dict, kind: str, whole: str) -> float:
    """SI value of one ``units`` in the target unit of ``kind`` (angles handled for frequencies)."""
    import pint

    ureg = _registry()
    target = DIMENSIONS[kind]
    try:
        unit = ureg.Unit("")
        for name, power in units.items():
            unit = unit * ureg.Unit(ureg.get_name(name)) ** power
    except (pint.errors.UndefinedUnitError, AttributeError, TypeError, ValueError, KeyError):
        names = ", ".join(units)
        raise UnitError(f"cannot read {whole!r} as a quantity: unknown unit in {names!r}") from None
    try:
        if kind == "frequency":
            return _frequency_factor(ureg, unit, whole)
        return float(ureg.Quantity(1.0, unit).to(target or "dimensionless").magnitude)
    except pint.errors.DimensionalityError:
        q = ureg.Quantity(1.0, unit)
        raise DimensionError(f"{whole!r} has dimension {q.dimensionality}, expected {target or 'a pure number'}"
                             ) from None
    except (OverflowError, ZeroDivisionError):
        raise UnitError(f"cannot read {whole!r} as a quantity: the unit's factor is out of range") from None


def _frequency_factor(ureg, unit, whole: str) -> float:
    """Hz per ``unit``: cycles per second, an angle per time divided by 2 pi rad per cycle."""
    root = ureg.get_root_units(unit)[1]
    angle = dict(root._units).get("radian", 0)
    if angle == 0:
        return float(ureg.Quantity(1.0, unit).to("1/s").magnitude)
    if angle != 1:
        raise DimensionError(f"{whole!r} is not a frequency: angle to the power {angle}")
    return float(ureg.Quantity(1.0, unit).to("radian/second").magnitude) / (2.0 * math.pi)
