"""The harmonics table as the measurement CSV of ``piezobeam identify``, extended.

The first columns are those of the measurement format (docs/identification.md): ``curve``,
``kind``, ``mode``, ``voltage_V``, ``frequency_Hz``, ``amplitude_UNIT`` (the fundamental)
and ``point_UNIT``.  The extra columns are named so that the identification reader, which
reads the quantities ``voltage``, ``frequency``, ``amplitude`` and ``point`` by the word
before the first underscore, passes over them: ``phase1_rad``, ``amplitude1_se_UNIT``,
``phase1_se_rad``, ``mean_UNIT``, ``mean_se_UNIT``, then ``amplitudeK_UNIT``,
``amplitudeK_se_UNIT``, ``phaseK_rad``, ``phaseK_se_rad`` for K = 2..H, and ``quantity``,
``noise_sd`` (SI units of the measured quantity), ``drift``, ``settled``, ``periods_used``,
``periods_discarded``, ``drive_V``, ``source``, ``step``.  NaN is written as an empty field.
"""

from __future__ import annotations

import csv
import io
import math

from .._textfiles import write_text
from ..errors import DataError
from ..identify.data import option_unit_factor

__all__ = ["write_table", "table_columns"]


def table_columns(harmonics: int, unit: str = "mm", point_unit: str | None = "mm") -> list[str]:
    """Column names of the written table (module docstring)."""
    names = ["curve", "kind", "mode", "voltage_V", "frequency_Hz", f"amplitude_{unit}"]
    names += [f"point_{point_unit}"] if point_unit else []
    names += ["phase1_rad", f"amplitude1_se_{unit}", "phase1_se_rad", f"mean_{unit}", f"mean_se_{unit}"]
    for k in range(2, harmonics + 1):
        names += [f"amplitude{k}_{unit}", f"amplitude{k}_se_{unit}", f"phase{k}_rad", f"phase{k}_se_rad"]
    return names + ["quantity", "noise_sd", "drift", "settled", "periods_used", "periods_discarded",
                    "drive_V", "source", "step"]


def _number(value, factor=1.0) -> str:
    return "" if value is None or not math.isfinite(value) else repr(float(value) * factor)


def _row(r, harmonics, fa, fp) -> list:
    out = [r.label, r.kind, "" if r.mode is None else r.mode, _number(r.voltage), _number(r.frequency_hz),
           _number(r.amplitude[1], fa)]
    out += [_number(r.point, fp)] if fp is not None else []
    out += [_number(r.phase[1]), _number(r.amplitude_se[1], fa), _number(r.phase_se[1]),
            _number(r.amplitude[0], fa), _number(r.amplitude_se[0], fa)]
    for k in range(2, harmonics + 1):
        out += [_number(r.amplitude[k], fa), _number(r.amplitude_se[k], fa), _number(r.phase[k]),
                _number(r.phase_se[k])]
    return out + [r.quantity, _number(r.noise), _number(r.drift), str(r.settled).lower(), r.periods_used,
                  r.periods_discarded, _number(r.drive_amplitude), r.source, "" if r.step is None else r.step]


def write_table(table, path=None, unit: str = "mm", point_unit: str = "mm") -> str:
    """Write a :class:`~piezobeam.records.HarmonicsTable` as CSV (module docstring).

    Parameters
    ----------
    table : HarmonicsTable
    path : str, Path or None
        Destination; None only returns the text.
    unit, point_unit : str
        Length units of the amplitude and point columns (checked by the identification
        reader's unit reader).  The point column is left out when no record states a point.

    Returns
    -------
    str

    Raises
    ------
    DataError
        A record without a voltage (no header value and no drive channel), or points known
        for some records only.
    """
    fa = 1.0 / option_unit_factor(unit, "amplitude", "unit")
    known = [math.isfinite(r.point) for r in table.rows]
    if any(known) and not all(known):
        r = table.rows[known.index(False)]
        raise DataError(f"{r.source}:{r.line}: {r.context}no measurement point, while other records state "
                        "one: add '# point = ...' or give the point as an option")
    fp = 1.0 / option_unit_factor(point_unit, "point", "point_unit") if all(known) else None
    for r in table.rows:
        if not math.isfinite(r.voltage):
            raise DataError(f"{r.source}:{r.line}: {r.context}no voltage amplitude: add '# voltage = ... V' "
                            "or a drive column (drive_V)")
    buf = io.StringIO()
    buf.write(f"# steady-state harmonics 0..{table.harmonics} of {len(table)} time record(s); "
              f"phases relative to the {'drive' if table.reference != 'time' else 'time origin'}\n")
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table_columns(table.harmonics, unit, point_unit if fp is not None else None))
    for r in table.rows:
        writer.writerow(_row(r, table.harmonics, fa, fp))
    text = buf.getvalue()
    if path is not None:
        write_text(path, text)
    return text


