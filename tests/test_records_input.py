"""Record files: formats (header sample rate, units, steps, HDF5), the table identify reads,
the command line, and every kind of bad input (one error naming file and line, or a warning)."""

import json
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.cli.main import main
from piezobeam.errors import DataError
from piezobeam.identify.data import read_measurements
from piezobeam.records import Record, extract_harmonics, read_records

F0, ZETA = 10.0, 0.08          # natural frequency Hz, damping ratio of the test oscillator
W0 = 2 * np.pi * F0


def exact(frequency_hz, u0):
    """Steady displacement phasor of x'' + 2 zeta w0 x' + w0^2 x = U0 cos(Omega t')."""
    w = 2 * np.pi * frequency_hz
    return u0 / (W0**2 - w**2 + 2j * ZETA * W0 * w)


def stepped(steps, rate=2000.0, noise=0.0, seed=0):
    """(t, x, U) of the oscillator from rest under U0_i cos(Omega_i t) on [t_i, t_i+1)."""
    t_all, x_all, u_all, y = [], [], [], [0.0, 0.0]
    for (t0, t1, u0, f) in steps:
        w = 2 * np.pi * f
        t = np.arange(int(round(t0 * rate)), int(round(t1 * rate))) / rate
        sol = solve_ivp(lambda s, z, u0=u0, w=w: [z[1], u0 * np.cos(w * s) - 2 * ZETA * W0 * z[1] - W0**2 * z[0]],
                        (t0, t1), y, t_eval=t, method="DOP853", rtol=1e-11, atol=1e-14, dense_output=True)
        y = sol.sol(t1)
        t_all.append(t)
        x_all.append(sol.y[0])
        u_all.append(u0 * np.cos(w * t))
    t, x, u = (np.concatenate(a) for a in (t_all, x_all, u_all))
    return t, x + noise * np.random.default_rng(seed).standard_normal(t.size), u


def write(path, header, names, columns, fmt="%.12g"):
    with open(path, "w") as fh:
        fh.write("".join(f"# {h}\n" for h in header) + ",".join(names) + "\n")
        np.savetxt(fh, np.column_stack(columns), delimiter=",", fmt=fmt)
    return path


def single(tmp_path, name="r.csv", duration=3.0, f=9.0, u0=2.0, noise=1e-7, header=(), drive=True):
    t, x, u = stepped([(0.0, duration, u0, f)], noise=noise)
    names, cols = ["time_s", "displacement_mm"], [t, 1e3 * x]
    if drive:
        names, cols = names + ["drive_V"], cols + [u]
    return write(tmp_path / name, [f"frequency = {f} Hz", f"voltage = {u0} V", *header], names, cols), t, x, u


def _close(row, reference, tol=1e-3):
    got = row.amplitude[1] * np.exp(1j * row.phase[1])
    se = np.hypot(row.amplitude_se[1], row.amplitude[1] * row.phase_se[1])
    assert abs(got - reference) <= 2 * tol * abs(reference) + 4 * se, (got, reference)


# ---------------------------------------------------------------- formats


def test_header_sample_rate_units_and_velocity(tmp_path):
    # no time column: '# sample_rate = 2 kHz'; units kHz, mV, cm, mm/s; 'NAME (UNIT)' columns
    t = np.arange(6000) / 2000.0
    u = 2.0 * np.cos(2 * np.pi * 9.0 * t)
    w = 2 * np.pi * 9.0
    steady = exact(9.0, 2.0)
    vel = np.real(1j * w * steady * np.exp(1j * w * t))  # a settled velocity record
    path = write(tmp_path / "v.csv", ["sample_rate = 2 kHz", "frequency = 0.009 kHz", "voltage = 2000 mV",
                                      "point = 37 cm", "curve = fig"],
                 ["velocity (mm/s)", "drive [V]"], [1e3 * vel, u])
    records = read_records(path)
    rec = records[0]
    assert (rec.sample_rate_hz, rec.frequency_hz, rec.voltage, rec.quantity, rec.label) == \
        (2000.0, 9.0, 2.0, "velocity", "fig")
    assert rec.point == pytest.approx(0.37)
    row = extract_harmonics(records, reference="drive").rows[0]
    _close(row, steady, tol=1e-9)  # divided by i Omega: the displacement harmonic, phase included
    assert row.periods_discarded == 0 and np.isnan(row.amplitude[0])


def test_stepped_record_from_drive_and_from_step_lines(tmp_path):
    plan = [(0.0, 2.5, 1.0, 9.0), (2.5, 5.0, 3.0, 9.0), (5.0, 7.5, 3.0, 11.0)]
    t, x, u = stepped(plan, noise=1e-7)
    auto = write(tmp_path / "auto.csv", [], ["time_s", "displacement_m", "drive_V"], [t, x, u])
    listed = write(tmp_path / "listed.csv", [f"step = {a} s, {u0} V, {f} Hz" for a, _, u0, f in plan],
                   ["time_s", "displacement_m"], [t, x])
    by_drive = extract_harmonics(read_records(auto))
    by_list = extract_harmonics(read_records(listed), reference="time")
    for table in (by_drive, by_list):
        assert len(table) == 3 and table.success
        assert [r.step for r in table.rows] == [1, 2, 3]
        assert np.allclose(table.voltage, [1.0, 3.0, 3.0], rtol=1e-3)
        assert np.allclose(table.frequency_hz, [9.0, 9.0, 11.0], rtol=1e-6)
        for row, (_, _, u0, f) in zip(table.rows, plan):
            _close(row, exact(f, u0))
            assert row.periods_discarded > 0  # each step starts with its own transient
    assert np.allclose(by_drive.amplitude[:, 1], by_list.amplitude[:, 1], rtol=2e-3)


def test_hdf5_matches_csv(tmp_path):
    h5py = pytest.importorskip("h5py")
    path, t, x, u = single(tmp_path)
    with h5py.File(tmp_path / "r.h5", "w") as fh:
        g = fh.create_group("run1")
        g.attrs["frequency"] = "9 Hz"
        g.attrs["voltage"] = 2.0
        g.attrs["point"] = "370 mm"
        g.create_dataset("time", data=t)
        g.create_dataset("displacement", data=1e3 * x).attrs["unit"] = "mm"
        g.create_dataset("drive", data=u)
    a = extract_harmonics(read_records(path)).rows[0]
    b = extract_harmonics(read_records(tmp_path / "r.h5")).rows[0]
    assert b.point == pytest.approx(0.37) and b.source.endswith("r.h5:/run1")
    assert np.allclose(a.amplitude, b.amplitude, rtol=1e-9) and np.allclose(a.phase[1:], b.phase[1:], atol=1e-9)


def test_table_is_read_by_identify(tmp_path):
    folder = tmp_path / "recs"
    folder.mkdir()
    for u0 in (1.0, 2.0, 4.0):
        single(folder, f"u{u0:g}.csv", u0=u0, header=("point = 370 mm", "curve = c1", "mode = 1"))
    table = extract_harmonics(read_records(folder), harmonics=4)
    text = table.to_csv(tmp_path / "h.csv", unit="um")
    header = text.splitlines()[1].split(",")
    assert {"amplitude_um", "phase1_rad", "amplitude1_se_um", "mean_um", "amplitude4_um", "phase4_se_rad",
            "noise_sd", "drift", "periods_used"} <= set(header)
    (curve,) = read_measurements(tmp_path / "h.csv")
    assert (curve.kind, curve.mode, curve.label) == ("amplitude", 1, "c1")
    assert np.allclose(curve.voltage, [1, 2, 4]) and np.allclose(curve.point, 0.37)
    assert np.allclose(curve.amplitude, table.amplitude[:, 1], rtol=1e-12)
    assert np.allclose(table.curves()[0].amplitude, curve.amplitude)
    for row, u0 in zip(table.rows, (1.0, 2.0, 4.0)):
        _close(row, exact(9.0, u0))


def test_cli_harmonics(tmp_path, capsys):
    path, *_ = single(tmp_path, header=("point = 0.37 m",))
    out, png = tmp_path / "t.csv", tmp_path / "t.png"
    assert main(["harmonics", str(path), "--harmonics", "2", "--out", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "all settled" in text and "r.csv" in text and out.exists() and png.stat().st_size > 1000
    assert main(["harmonics", str(path), "--out", str(out)]) == 2  # exists: refused without --force
    assert "--force" in capsys.readouterr().err
    assert main(["harmonics", str(path), "--out", str(path), "--force"]) == 2  # never the input
    capsys.readouterr()
    assert main(["harmonics", str(path), "--harmonics", "2", "--out", str(out), "--force"]) == 0
    capsys.readouterr()
    assert main(["harmonics", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = data["records"][0]
    assert data["success"] and len(row["amplitude_m"]) == 4 and row["settled"]
    assert row["amplitude_m"][1] == pytest.approx(abs(exact(9.0, 2.0)), rel=3e-3)
    bad = write(tmp_path / "bad.csv", ["frequency = 9 Hz"], ["time_s", "displacement_mm"],
                [np.arange(100) / 2000.0, np.zeros(100)])
    assert main(["harmonics", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "bad.csv:3" in err[0] and "periods" in err[0]


# ---------------------------------------------------------------- bad input


def test_too_few_periods(tmp_path):
    path, *_ = single(tmp_path, duration=0.3)  # 2.7 periods of 9 Hz
    with pytest.raises(DataError, match=r"r\.csv:4: .*only 2\.7 periods .*at least 4"):
        extract_harmonics(read_records(path))


def test_clipped_in_the_steady_part_is_an_error(tmp_path):
    t, x, u = stepped([(0.0, 3.0, 2.0, 9.0)])
    level = 0.8 * abs(exact(9.0, 2.0))
    path = write(tmp_path / "c.csv", ["frequency = 9 Hz"], ["time_s", "displacement_m"], [t, np.clip(x, -1, level)])
    with pytest.raises(DataError, match=r"c\.csv:(\d+): .*displacement clipped") as info:
        extract_harmonics(read_records(path))
    line = int(str(info.value).split(":")[1])
    assert float(path.read_text().splitlines()[line - 1].split(",")[1]) == pytest.approx(level)


def test_clipped_only_in_the_transient_is_a_warning(tmp_path):
    # driven below resonance from rest: the start-up beat overshoots the steady amplitude
    t, x, u = stepped([(0.0, 4.0, 2.0, 8.0)])
    steady = abs(exact(8.0, 2.0))
    assert x.max() > 1.2 * steady
    path = write(tmp_path / "c.csv", ["frequency = 8 Hz"], ["time_s", "displacement_m", "drive_V"],
                 [t, np.clip(x, -1, 1.05 * steady), u])
    table = extract_harmonics(read_records(path))
    assert any("clipped" in w and "transient" in w and "c.csv:" in w for w in table.warnings)
    _close(table.rows[0], exact(8.0, 2.0))


def test_nan_samples_are_dropped_with_a_warning(tmp_path):
    path, t, x, u = single(tmp_path, noise=0.0)
    lines = path.read_text().splitlines()
    for i in (500, 3000, 4001):
        fields = lines[i].split(",")
        lines[i] = ",".join([fields[0], "nan" if i != 3000 else "", fields[2]])
    path.write_text("\n".join(lines) + "\n")
    records = read_records(path)
    assert any("3 missing displacement sample(s)" in w and "501, 3001, 4002" in w for w in records.warnings)
    table = extract_harmonics(records)
    assert table.warnings == records.warnings
    _close(table.rows[0], exact(9.0, 2.0))


def test_sample_rate_contradicting_the_time_column(tmp_path):
    path, *_ = single(tmp_path, header=("sample_rate = 1 kHz",))  # the time column says 2 kHz
    with pytest.raises(DataError, match=r"r\.csv:3: sample_rate = 1 kHz contradicts the time column .*2000"):
        read_records(path)


def test_irregular_time_column(tmp_path):
    path, *_ = single(tmp_path)
    lines = path.read_text().splitlines()
    fields = lines[1000].split(",")
    lines[1000] = ",".join([repr(float(fields[0]) + 0.4 / 2000.0)] + fields[1:])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"r\.csv:1001: time .* off the uniform sampling"):
        read_records(path)


def test_drive_missing_where_phases_are_asked_for(tmp_path):
    path, *_ = single(tmp_path, drive=False)
    with pytest.raises(DataError, match=r"r\.csv:4: .*no drive channel"):
        extract_harmonics(read_records(path), reference="drive")
    row = extract_harmonics(read_records(path)).rows[0]  # auto: amplitudes, no phases
    assert np.isnan(row.phase[1]) and row.amplitude[1] == pytest.approx(abs(exact(9.0, 2.0)), rel=3e-3)


@pytest.mark.parametrize("header, names, row, message", [
    (["frequency = 9 Hz"], "time_s,displacement_mm", "0.001,abc", r"x\.csv:4: field 2: not a number: 'abc'"),
    (["frequency = 9 Hz"], "time_s,displacement_furlong/s", "0.001,1", r"x\.csv:2: column .*furlong"),
    (["frequency = 9 Hz"], "displacement_mm", "1", r"x\.csv: no sample rate"),
    ([], "time_s,displacement_mm", "0.001,1", r"x\.csv: no excitation frequency"),
    (["frequency = 9 Hz"], "time_s,displacement_mm,velocity_mm/s", "0.001,1,1", r"x\.csv:2: .*quantity"),
    (["frequency = 9 Hz", "voltage = 3 kg"], "time_s,displacement_mm", "0.001,1", r"x\.csv:2: voltage:"),
    (["frequency = 9 Hz"], "time_s,displacement", "0.001,1", r"x\.csv:2: column 'displacement' needs a unit"),
])
def test_bad_files_name_file_and_line(tmp_path, header, names, row, message):
    first = ",".join(["0"] * len(row.split(",")))
    text = "".join(f"# {h}\n" for h in header) + names + "\n" + first + "\n" + row + "\n"
    (tmp_path / "x.csv").write_text(text)
    with pytest.raises(DataError, match=message):
        read_records(tmp_path / "x.csv")


def test_a_record_that_never_settles_is_reported(tmp_path):
    rec = Record(response=np.zeros(10), quantity="displacement", sample_rate_hz=1.0, start_s=0.0, frequency_hz=1.0)
    t, x, u = stepped([(0.0, 1.0, 2.0, 9.0)])  # 9 periods, time constant 0.2 s
    rec = replace(rec, response=x, sample_rate_hz=2000.0, frequency_hz=9.0, drive=u)
    table = extract_harmonics(rec, tol=1e-4)
    assert not table.success and not table.rows[0].settled and "did not settle" in table.message
    assert table.rows[0].periods_used == 4


def test_coarsely_quantised_records_are_not_clipped(tmp_path):
    # written with 3 significant digits: flat peaks of a few samples, all at one value
    t, x, u = stepped([(0.0, 3.0, 2.0, 9.0)])
    coarse = np.array([float(f"{v:.3g}") for v in 1e3 * x])
    path = write(tmp_path / "q.csv", ["frequency = 9 Hz"], ["time_s", "displacement_mm", "drive_V"],
                 [t, coarse, np.round(u, 3)])
    table = extract_harmonics(read_records(path))
    assert not any("clipped" in w for w in table.warnings)
    # rounding to 3 digits of values up to 2.1 mm: steps of at most 0.01 mm, error sd <= step / sqrt(12)
    assert 0.3e-5 / np.sqrt(12) < table.rows[0].noise <= 1e-5 / np.sqrt(12)
    _close(table.rows[0], exact(9.0, 2.0))


def test_frequency_refined_from_the_drive(tmp_path):
    # the header states 9 Hz, the generator ran at 9.02 Hz: the drive's frequency is used
    t, x, u = stepped([(0.0, 3.0, 2.0, 9.02)], noise=1e-7)
    path = write(tmp_path / "f.csv", ["frequency = 9 Hz", "voltage = 2 V"], ["time_s", "displacement_m", "drive_V"],
                 [t, x, u])
    table = extract_harmonics(read_records(path))
    assert table.frequency_hz[0] == pytest.approx(9.02, rel=1e-7)
    assert any("drive runs at 9.02 Hz" in w for w in table.warnings)
    _close(table.rows[0], exact(9.02, 2.0))


def test_steps_found_in_a_noisy_drive(tmp_path):
    plan = [(0.0, 3.0, 1.0, 9.0), (3.0, 6.0, 1.5, 9.0), (6.0, 9.0, 1.5, 9.5)]
    t, x, u = stepped(plan, noise=1e-7)
    u = u + 0.01 * np.random.default_rng(5).standard_normal(u.size)  # 1 % of the smaller step's amplitude
    path = write(tmp_path / "s.csv", [], ["time_s", "displacement_m", "drive_V"], [t, x, u])
    table = extract_harmonics(read_records(path))
    assert len(table) == 3 and table.success
    assert np.allclose(table.voltage, [1.0, 1.5, 1.5], rtol=2e-3)
    assert np.allclose(table.frequency_hz, [9.0, 9.0, 9.5], rtol=1e-5)
    for row, (_, _, u0, f) in zip(table.rows, plan):
        _close(row, exact(f, u0))


def test_cli_prints_warnings(tmp_path, capsys):
    path, *_ = single(tmp_path)
    lines = path.read_text().splitlines()
    lines[100] = ",".join([lines[100].split(",")[0], "nan", lines[100].split(",")[2]])
    path.write_text("\n".join(lines) + "\n")
    assert main(["harmonics", str(path)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: ") and "r.csv: 1 missing displacement sample(s)" in err and "line(s) 101" in err


def test_hdf5_stepped_record_and_missing_dataset(tmp_path):
    h5py = pytest.importorskip("h5py")
    plan = [(0.0, 3.0, 1.0, 9.0), (3.0, 6.0, 2.0, 11.0)]
    t, x, u = stepped(plan, noise=1e-7)
    with h5py.File(tmp_path / "s.h5", "w") as fh:
        fh.attrs["sample_rate"] = "2 kHz"
        fh.attrs["step"] = [f"{a} s, {u0} V, {f} Hz" for a, _, u0, f in plan]
        fh.create_dataset("velocity", data=np.gradient(x, 1 / 2000.0))  # a second-order difference
    table = extract_harmonics(read_records(tmp_path / "s.h5"), reference="time")
    assert [r.step for r in table.rows] == [1, 2] and np.allclose(table.voltage, [1.0, 2.0])
    for row, (_, _, u0, f) in zip(table.rows, plan):  # the difference's error: (Omega h)^2 / 6
        assert row.amplitude[1] == pytest.approx(abs(exact(f, u0)), rel=2e-3)
    with h5py.File(tmp_path / "e.h5", "w") as fh:
        fh.create_dataset("temperature", data=np.zeros(3))
    with pytest.raises(DataError, match=r"e\.h5: no group holds a displacement"):
        read_records(tmp_path / "e.h5")


def test_table_refuses_rows_identify_could_not_read(tmp_path):
    # no '# voltage' line: the drive's amplitude stands in; without a drive there is no voltage
    with_drive, *_ = single(tmp_path)
    bare, *_ = single(tmp_path, "nov.csv", drive=False)
    for p in (with_drive, bare):
        p.write_text(p.read_text().replace("# voltage = 2.0 V\n", ""))
    assert extract_harmonics(read_records(with_drive)).voltage[0] == pytest.approx(2.0, rel=1e-6)
    with pytest.raises(DataError, match=r"nov\.csv:\d+: no voltage amplitude"):
        extract_harmonics(read_records(bare)).to_csv()
    other, *_ = single(tmp_path, "p.csv", header=("point = 370 mm",))
    mixed = extract_harmonics(read_records(with_drive, other))
    with pytest.raises(DataError, match=r"r\.csv:\d+: no measurement point"):
        mixed.to_csv()
    assert np.allclose(extract_harmonics(read_records(with_drive, other, point=0.2)).point, [0.2, 0.37])
