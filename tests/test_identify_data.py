"""Measurement files: units, curves, comments, and one test per kind of bad file."""

from __future__ import annotations

import numpy as np
import pytest

from piezobeam.errors import DataError
from piezobeam.identify import Curve, read_csv, read_measurements, write_csv


def _write(tmp_path, text, name="data.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_units_are_converted_to_si(tmp_path):
    path = _write(tmp_path, "voltage_mV,frequency_kHz,amplitude_um,point_cm\n"
                            "1000,0.01558,1500,37\n2000,0.01558,2500,37\n")
    (curve,) = read_csv(path)
    assert np.allclose(curve.voltage, [1.0, 2.0])
    assert np.allclose(curve.frequency_hz, 15.58)
    assert np.allclose(curve.amplitude, [1.5e-3, 2.5e-3])
    assert np.allclose(curve.point, 0.37)
    assert curve.kind == "amplitude" and curve.mode is None
    assert list(curve.lines) == [2, 3]


def test_comments_curves_kinds_and_modes(tmp_path):
    text = ("# measured 2001-05-17\n"
            "curve,kind,mode,voltage_V,frequency_Hz,amplitude_mm,point_mm,notes\n"
            "a,amplitude,1,10,15.58,1.0,370,first\n"
            "  # a comment inside\n"
            "\n"
            "a,amplitude,1,20,15.58,1.8,370,\n"
            "b,backbone,2,10,97.9,0.2,370,\n"
            "b,backbone,2,20,97.5,0.3,370,\n")
    a, b = read_csv(_write(tmp_path, text))
    assert (a.label, a.kind, a.mode, len(a)) == ("a", "amplitude", 1, 2)
    assert (b.label, b.kind, b.mode) == ("b", "backbone", 2)
    assert list(a.lines) == [3, 6]
    assert np.allclose(b.frequency_hz, [97.9, 97.5])


def test_point_option_when_the_column_is_missing(tmp_path):
    path = _write(tmp_path, "voltage_V,frequency_Hz,amplitude_m\n10,15.58,0.001\n")
    (curve,) = read_measurements(path, point=0.37)
    assert np.allclose(curve.point, 0.37)


def test_sweep_is_inferred_and_several_files_concatenate(tmp_path):
    one = _write(tmp_path, "voltage_V,frequency_Hz,amplitude_mm,point_mm\n50,15,1,370\n50,16,2,370\n", "a.csv")
    two = _write(tmp_path, "voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n20,15,2,370\n", "b.csv")
    sweep, amplitude = read_measurements(one, two)
    assert sweep.kind == "sweep" and amplitude.kind == "amplitude"
    assert sweep.source.endswith("a.csv") and amplitude.source.endswith("b.csv")


def test_write_then_read_round_trip(tmp_path):
    curve = Curve("backbone", [1.0, 2.0], [97.9, 97.5], [1e-4, 2e-4], 0.37, mode=2, label="fig4")
    path = tmp_path / "out.csv"
    write_csv(path, curve, amplitude_unit="um", comment="synthetic\nsecond line")
    (back,) = read_csv(path)
    assert (back.kind, back.mode, back.label) == ("backbone", 2, "fig4")
    assert np.allclose(back.amplitude, curve.amplitude, rtol=1e-14)
    assert np.allclose(back.frequency_hz, curve.frequency_hz, rtol=1e-14)
    assert list(curve.table()) == ["curve", "kind", "mode", "voltage_V", "frequency_Hz", "amplitude_m", "point_m"]


BAD_FILES = {
    "missing column": ("voltage_V,amplitude_mm,point_mm\n10,1,370\n", 1, "missing column(s) frequency_UNIT"),
    "missing point": ("voltage_V,frequency_Hz,amplitude_mm\n10,15,1\n", 1, "point_UNIT (or give the point"),
    "no unit": ("voltage,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n", 1, "needs a unit"),
    "unknown unit": ("voltage_V,frequency_Hz,amplitude_furlongz,point_mm\n10,15,1,370\n", 1, "unknown unit 'furlongz'"),
    "wrong dimension": ("voltage_V,frequency_Hz,amplitude_kg,point_mm\n10,15,1,370\n", 1, "cannot express amplitude"),
    "circular frequency": ("voltage_V,frequency_rad/s,amplitude_mm,point_mm\n10,15,1,370\n", 1, "in Hz"),
    "duplicate column": ("voltage_V,voltage_mV,frequency_Hz,amplitude_mm,point_mm\n1,1,15,1,370\n", 1, "more than one voltage"),
    "empty": ("", 1, "empty file"),
    "comments only": ("# nothing\n# here\n", 2, "empty file"),
    "header only": ("# c\nvoltage_V,frequency_Hz,amplitude_mm,point_mm\n", 2, "no data rows"),
    "nan": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n20,15,nan,370\n", 3, "finite number"),
    "not a number": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,abc,370\n", 2, "not a number: 'abc'"),
    "empty field": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,,1,370\n", 2, "frequency: not a number"),
    "negative amplitude": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,-1,370\n", 2, "amplitude: must not be negative"),
    "negative voltage": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n# x\n-10,15,1,370\n", 3, "voltage: must not be negative"),
    "negative frequency": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,-15,1,370\n", 2, "frequency: must not be negative"),
    "zero frequency": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,0,1,370\n", 2, "frequency: must be positive"),
    "short row": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1\n", 2, "expected at least 4 fields"),
    "unknown kind": ("kind,voltage_V,frequency_Hz,amplitude_mm,point_mm\nspectrum,10,15,1,370\n", 2, "unknown curve kind 'spectrum'"),
    "bad mode": ("mode,voltage_V,frequency_Hz,amplitude_mm,point_mm\n0,10,15,1,370\n", 2, "mode: expected a positive integer"),
    "kind differs": ("curve,kind,voltage_V,frequency_Hz,amplitude_mm,point_mm\na,amplitude,10,15,1,370\n"
                     "a,backbone,20,15,1,370\n", 3, "kind differs within curve 'a'"),
    "both vary": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n20,16,1,370\n", 2,
                  "add a kind column"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files_name_the_file_and_line(tmp_path, case):
    text, line, fragment = BAD_FILES[case]
    path = _write(tmp_path, text, "bad.csv")
    with pytest.raises(DataError) as err:
        read_csv(path)
    message = str(err.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert fragment in message


def test_unreadable_file_is_a_data_error(tmp_path):
    with pytest.raises(DataError, match="cannot read"):
        read_csv(tmp_path / "missing.csv")
    with pytest.raises(DataError, match="no measurement files"):
        read_measurements()
