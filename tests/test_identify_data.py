"""Measurement files: units, curves, comments, and one test per kind of bad file."""

from __future__ import annotations

import numpy as np
import pytest

from piezobeam.errors import DataError, PiezobeamError
from piezobeam.identify import Curve, fit, read_csv, read_measurements, synthesize, write_csv
from piezobeam.identify.data import unit_factor
from piezobeam.identify.problem import check_points
from piezobeam.system import default_system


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


def test_kind_names_are_looked_up_once():
    from piezobeam.identify import KINDS
    from piezobeam.identify.kinds import CURVE_KINDS

    assert KINDS == ("amplitude", "backbone", "sweep") == tuple(CURVE_KINDS)
    sweep = Curve("sweep", 20.0, [15.0, 16.0], [1e-4, 2e-4], 0.37)
    assert sweep.curve_kind is CURVE_KINDS["sweep"]
    assert sweep.abscissa[1] == "frequency (Hz)" and list(sweep.abscissa[0]) == [15.0, 16.0]
    assert Curve("backbone", [1.0, 2.0], 97.9, [1e-4, 2e-4], 0.37).abscissa[1].startswith("voltage")
    with pytest.raises(PiezobeamError, match="kind: unknown curve kind 'spectrum'"):
        Curve("spectrum", 1.0, 15.0, [1e-4], 0.37)


BAD_FILES = {
    "missing column": ("voltage_V,amplitude_mm,point_mm\n10,1,370\n", 1, "missing column(s) frequency_UNIT"),
    "missing point": ("voltage_V,frequency_Hz,amplitude_mm\n10,15,1\n", 1, "point_UNIT (or give the point"),
    "no unit": ("voltage,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n", 1, "needs a unit"),
    "unknown unit": ("voltage_V,frequency_Hz,amplitude_furlongz,point_mm\n10,15,1,370\n", 1, "unknown unit 'furlongz'"),
    "wrong dimension": ("voltage_V,frequency_Hz,amplitude_kg,point_mm\n10,15,1,370\n", 1, "cannot express amplitude"),
    "angle squared": ("voltage_V,frequency_rad**2/s,amplitude_mm,point_mm\n10,15,1,370\n", 1,
                      "cannot express frequency"),
    "duplicate column": ("voltage_V,voltage_mV,frequency_Hz,amplitude_mm,point_mm\n1,1,15,1,370\n", 1,
                         "more than one voltage"),
    "empty": ("", 1, "empty file"),
    "comments only": ("# nothing\n# here\n", 2, "empty file"),
    "header only": ("# c\nvoltage_V,frequency_Hz,amplitude_mm,point_mm\n", 2, "no data rows"),
    "nan": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1,370\n20,15,nan,370\n", 3, "finite number"),
    "not a number": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,abc,370\n", 2, "not a number: 'abc'"),
    "empty field": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,,1,370\n", 2, "frequency: not a number"),
    "negative amplitude": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,-1,370\n", 2,
                           "amplitude: must not be negative"),
    "negative voltage": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n# x\n-10,15,1,370\n", 3,
                         "voltage: must not be negative"),
    "negative frequency": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,-15,1,370\n", 2,
                           "frequency: must not be negative"),
    "zero frequency": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,0,1,370\n", 2, "frequency: must be positive"),
    "short row": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15,1\n", 2, "expected at least 4 fields"),
    "extra field": ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n1,15.58,0.2,370\n1,15.58,0.3,370,5\n", 3,
                    "5 fields but the header (line 1) names 4 columns"),
    "extra field after ignored column": ("voltage_V,frequency_Hz,amplitude_mm,point_mm,note\n"
                                         "1,15.58,0.3,370,ok,5\n", 2, "6 fields but the header"),
    "unknown kind": ("kind,voltage_V,frequency_Hz,amplitude_mm,point_mm\nspectrum,10,15,1,370\n", 2,
                     "unknown curve kind 'spectrum'"),
    "bad mode": ("mode,voltage_V,frequency_Hz,amplitude_mm,point_mm\n0,10,15,1,370\n", 2,
                 "mode: expected a positive integer"),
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


def test_trailing_empty_fields_are_not_extra_values(tmp_path):
    path = _write(tmp_path, "voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15.58,1,370,\n20,15.58,2,370, \n")
    (curve,) = read_csv(path)
    assert np.allclose(curve.amplitude, [1e-3, 2e-3]) and np.allclose(curve.point, 0.37)


def test_unit_factor_is_the_header_check():
    assert unit_factor("mm", "amplitude") == pytest.approx(1e-3)
    assert unit_factor("kHz", "frequency") == pytest.approx(1e3)
    with pytest.raises(PiezobeamError, match="unit 'kg' cannot express amplitude"):
        unit_factor("kg", "amplitude")
    with pytest.raises(PiezobeamError, match="unknown unit 'furlongz'"):
        unit_factor("furlongz", "point")
    with pytest.raises(PiezobeamError, match=r"unknown unit '2\*\*1000'"):
        unit_factor("2**1000", "amplitude")


@pytest.mark.parametrize("unit, hz_per_unit", [
    ("Hz", 1.0), ("kHz", 1e3), ("1/s", 1.0), ("rad/s", 1 / (2 * np.pi)), ("rpm", 1 / 60),
    ("cycle/s", 1.0), ("deg/s", 1 / 360), ("revolution/minute", 1 / 60)])
def test_frequency_columns_in_any_unit(tmp_path, unit, hz_per_unit):
    # 15.58 Hz written in the unit: rad/s and rpm are angular, Hz and cycle/s cyclic
    value = 15.58 / hz_per_unit
    path = _write(tmp_path, f"voltage_V,frequency_{unit},amplitude_mm,point_mm\n10,{value!r},1.0,370\n")
    (curve,) = read_csv(path)
    assert curve.frequency_hz[0] == pytest.approx(15.58, rel=1e-12)


def test_huge_values_are_refused_not_overflowed(tmp_path):
    path = _write(tmp_path, "voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15.58,1e300,370\n")
    with pytest.raises(DataError, match=r"data.csv:2: amplitude: 1e300 is beyond any measurement"):
        read_csv(path)


def test_write_csv_errors(tmp_path):
    curve = Curve("amplitude", [1.0, 2.0], 15.58, [1e-4, 2e-4], 0.37)
    with pytest.raises(PiezobeamError, match="amplitude_unit: unit 'kg' cannot express amplitude"):
        write_csv(tmp_path / "a.csv", curve, amplitude_unit="kg")
    with pytest.raises(PiezobeamError, match="point_unit: unknown unit 'furlongz'"):
        write_csv(tmp_path / "a.csv", curve, point_unit="furlongz")
    assert not (tmp_path / "a.csv").exists()
    missing = tmp_path / "no" / "such" / "dir" / "a.csv"
    with pytest.raises(PiezobeamError, match=f"cannot write {missing}"):
        write_csv(missing, curve)


OFF_BEAM = "voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15.58,1,370\n# comment\n20,15.58,1.5,1000\n"


def test_points_off_the_beam_name_the_file_and_line(tmp_path):
    system = default_system()  # beam 0.4 m long
    path = _write(tmp_path, OFF_BEAM, "off.csv")
    curves = read_csv(path)
    with pytest.raises(DataError) as err:
        check_points(system, curves)
    assert str(err.value) == f"{path}:4: point: 1 m lies outside the beam (0 to 0.4 m)"
    with pytest.raises(DataError, match=f"^{path}:4: point: 1 m lies outside"):
        fit(system, curves, ["d31_2"])
    check_points(system, read_csv(_write(tmp_path, OFF_BEAM.replace("1000", "400"), "end.csv")))
    synthetic = Curve("amplitude", [1.0, 2.0], 15.58, [1e-4, 2e-4], [0.37, -0.1], label="mine")
    with pytest.raises(PiezobeamError, match="curve 'mine', row 2: point: -0.1 m lies outside the beam"):
        check_points(system, [synthetic])


def test_synthesize_rejects_a_point_off_the_beam():
    with pytest.raises(PiezobeamError, match="point: 1 m lies outside the beam"):
        synthesize(default_system(), [10.0, 20.0], frequency_hz=15.58, point=1.0)
