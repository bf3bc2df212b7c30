"""Careless and hostile input: exit codes, units, bounds, files that are never lost (issue 10).

Every command goes through the top-level group, in-process, as a user's shell would run it.
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
import pytest
from click.testing import CliRunner

from piezobeam.cli.main import cli, main
from piezobeam.errors import ConfigError, PiezobeamError
from piezobeam.report import Step, StepOutput
from piezobeam.system import default_system, dumps, load, loads
from piezobeam.system.units import to_si

F1 = 15.577485  # first natural frequency of the paper set-up, Hz (modes test, Wittrick-Williams)


def run(*args):
    """(exit code, stdout, stderr) of ``piezobeam ARGS``; never lets an exception through."""
    result = CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def paper_file(tmp_path):
    path = tmp_path / "system.toml"
    path.write_text(dumps(default_system()), encoding="utf-8")
    return path


def _free_free(tmp_path):
    text = dumps(default_system()).replace('left = "clamped"', 'left = "free"')
    path = tmp_path / "free.toml"
    path.write_text(text.replace("[beam]\n", "[beam]\nallow_rigid_modes = true\n"), encoding="utf-8")
    return path


# --- item 1 and 16: one rule for exit codes ------------------------------------------------

def _ok(ctx):
    return StepOutput("Fine.")


def _broken(ctx):
    raise RuntimeError("injected failure")


def test_report_exit_code_reaches_the_shell(tmp_path, monkeypatch):
    import piezobeam.report as report

    steps = (Step("fine", "Fine", _ok), Step("bad", "Bad", _broken))
    monkeypatch.setattr(report, "builtin_steps", lambda: steps)
    assert main(["report", "--out", str(tmp_path / "r"), "--no-progress"]) == 1
    assert json.loads((tmp_path / "r/summary.json").read_text())["n_failed"] == 1
    monkeypatch.setattr(report, "builtin_steps", lambda: (Step("fine", "Fine", _ok),))
    assert main(["report", "--out", str(tmp_path / "s"), "--no-progress"]) == 0


@pytest.mark.parametrize("args", [
    ("modes", "--count", "0"), ("response", "--voltage", "lots"), ("frf", "--voltage", "1", "--points", "1"),
    ("simulate", "--voltage", "-1"), ("fem", "modes", "--count", "0"), ("synth", "--voltage-range", "1"),
    ("identify",), ("config", "check", "missing.toml"), ("nonsense",), ("modes", "--bogus"),
    ("response", "--voltage", "1", "--strain-limit", "nan"), ("simulate", "--voltage", "1", "--rate", "nan"),
    ("simulate", "--voltage", "1", "--tol", "nan"), ("synth", "--voltage-range", "1", "2", "--noise", "nan",
                                                     "--out", "never.csv"),
])
def test_every_usage_error_is_exit_2_and_one_line(args):
    code, out, err = run(*args)
    assert code == 2
    one_error_line(err)


@pytest.mark.parametrize("args", [(), ("fem",), ("config",)])
def test_a_group_without_command_shows_its_help(args):
    code, out, err = run(*args)
    assert code == 0 and "Commands:" in out and err == ""


def test_failed_computation_is_exit_1_and_one_line():
    # the fold search of the single-harmonic balance fails at 30 kV (hb/frf.py); the command
    # reports a failed computation, without a traceback
    code, out, err = run("frf", "--voltage", "3e4", "--points", "40")
    assert code in (0, 1), err
    if code == 1:
        one_error_line(err)
    else:  # once the balance handles it: an answer without NaN
        assert "nan" not in out.lower()


def test_interrupt_is_one_line_and_exit_130(monkeypatch):
    import piezobeam.modal as modal

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(modal, "exact_modes", interrupted)
    code, out, err = run("modes")
    assert code == 130 and err.strip() == "interrupted"


def test_termination_request_is_an_interrupt(monkeypatch, capsys):
    import signal

    import piezobeam.modal as modal

    def terminated(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler interrupts the sleep
        raise AssertionError("SIGTERM was not handled")

    monkeypatch.setattr(modal, "exact_modes", terminated)
    before = signal.getsignal(signal.SIGTERM)
    assert main(["modes"]) == 130
    assert capsys.readouterr().err.strip() == "interrupted"
    assert signal.getsignal(signal.SIGTERM) is before


def test_runtime_warnings_do_not_reach_stderr():
    code, out, err = run("simulate", "--voltage", "0")
    assert code == 0 and err == ""
    assert "nan" not in out.lower()


# --- item 3: frequencies in any unit -------------------------------------------------------

HZ_PER_UNIT = {"Hz": 1.0, "kHz": 1e3, "mHz": 1e-3, "1/s": 1.0, "rad/s": 1 / (2 * math.pi),
               "rpm": 1 / 60, "cycle/s": 1.0, "revolution/minute": 1 / 60, "deg/s": 1 / 360}


@pytest.mark.parametrize("unit", HZ_PER_UNIT)
def test_to_si_frequency_units(unit):
    # 2 pi rad/s, 60 rpm, 360 deg/s and one cycle per second are all 1 Hz
    assert to_si(f"{1 / HZ_PER_UNIT[unit]!r} {unit}", "frequency") == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("text, kind, si", [
    ("400 mm", "length", 0.4), ("400mm", "length", 0.4), ("66.7GPa", "pressure", 66.7e9),
    ("7.8 g/cm^3", "density", 7800.0), ("7.8 g/cm**3", "density", 7800.0), ("-210 pm/V", "d31", -2.1e-10),
    ("3.165 us", "time", 3.165e-6), ("0.15 1/s", "rate", 0.15), ("1 kg*m/s^2/m**2", "pressure", 1.0),
    ("1 N / (mm mm)", "pressure", 1e6), ("1e-3", "length", 1e-3), ("5 um", "length", 5e-6),
])
def test_to_si_reads_units_without_evaluating(text, kind, si):
    assert to_si(text, kind) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text", ["2**1000 mm", "(10**10)**(10**10) mm", "mm", "1 m**13", "1.2.3 m", "1 m/",
                                  "1 ((((((((((m))))))))))", "1 (m", "1 m)", "1 furlongz", "1 kg", "x" * 300,
                                  "1 m" + " m" * 20, "__import__('os') m"])
@pytest.mark.timeout(10)  # a guard against a parser that evaluates: (10**10)**(10**10) would never return
def test_to_si_refuses_arithmetic_and_nonsense_at_once(text):
    with pytest.raises(ValueError):
        to_si(text, "length")


@pytest.mark.parametrize("unit", ["rad/s", "rpm", "kHz", "cycle/s"])
def test_commands_run_at_the_converted_frequency(unit):
    value = f"{F1 / HZ_PER_UNIT[unit]!r} {unit}"
    code, out, _ = run("response", "--voltage", "1", "--frequency", value, "--json")
    assert code == 0 and json.loads(out)["points"][0]["frequency_hz"] == pytest.approx(F1, rel=1e-9)
    code, out, _ = run("simulate", "--voltage", "1", "--frequency", value, "--periods", "8", "--json")
    assert code == 0 and json.loads(out)["frequency_hz"] == pytest.approx(F1, rel=1e-9)


def test_fem_response_and_synth_convert_angular_frequency(tmp_path):
    value = f"{2 * math.pi * F1!r} rad/s"
    code, out, err = run("fem", "response", "--voltage", "1", "--frequency", value, "--periods", "2",
                         "--no-richardson", "--json")
    assert json.loads(out)["points"][0]["frequency_hz"] == pytest.approx(F1, rel=1e-9), err
    code, out, err = run("synth", "--voltage-range", "1", "2", "--count", "2", "--frequency", value,
                         "--noise", "0", "--out", tmp_path / "s.csv")
    assert code == 0, err
    from piezobeam.identify import read_csv

    assert read_csv(tmp_path / "s.csv")[0].frequency_hz == pytest.approx(F1, rel=1e-9)


# --- item 6: rigid-body modes ----------------------------------------------------------------

def test_rigid_body_mode_is_named_with_the_file(tmp_path):
    path = _free_free(tmp_path)
    for args in (("response", path, "--voltage", "1"), ("frf", path, "--voltage", "1"),
                 ("simulate", path, "--voltage", "1", "--frequency", "50"),
                 ("synth", path, "--voltage-range", "1", "2", "--out", tmp_path / "x.csv")):
        code, out, err = run(*args)
        line = one_error_line(err)
        assert code == 2 and str(path) in line and "mode 1 is a rigid-body mode" in line, line
        assert "nan" not in out.lower()
    code, out, err = run("response", path, "--voltage", "1", "--mode", "3")
    assert code == 0 and "nan" not in out.lower(), err


# --- item 8: no hang ----------------------------------------------------------------------

@pytest.mark.timeout(60)  # a guard against a hang; refused while the file is read
@pytest.mark.parametrize("value, match", [
    ('"(10**10)**(10**10) mm"', "expected a number first"),
    ('"2**1000 mm"', "no arithmetic"),
    ("1e-300", "outside the physical range"),
    ('"mm"', "expected a number first"),
    ('"3 parsec"', "outside the physical range"),
    ('"1 m**1000"', "power 1000 beyond"),
])
def test_hostile_lengths_and_moduli_fail_fast(tmp_path, value, match):
    text = dumps(default_system())
    key = "youngs_modulus" if value == "1e-300" else "length"
    lines = text.splitlines()
    beam = lines.index("[beam]")
    i = next(j for j in range(beam, len(lines)) if lines[j].startswith(f"{key} ="))
    lines[i] = f"{key} = {value}"
    path = tmp_path / "hostile.toml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    for command in ("config", "modes"):
        code, out, err = run(*((command, "check") if command == "config" else (command,)), path)
        line = one_error_line(err)
        assert code == 2 and f"beam.{key}" in line and match in line, line


def test_modal_bracketing_is_bounded():
    from piezobeam.errors import SolverError
    from piezobeam.modal import exact_modes_of_segments

    # a beam whose stiffness underflows: the count never grows; the search stops with an error
    with pytest.raises((SolverError, ConfigError)):
        exact_modes_of_segments([0.0, 1.0], [1e-300], [1e300], "clamped", "free", 3)


# --- item 9: memory of simulate ----------------------------------------------------------------

def test_simulate_history_follows_the_periods_used():
    from piezobeam.integrate import simulate
    from piezobeam.integrate.examples import single_mode

    duffing = single_mode(d=0.1, eps1=0.1)
    result = simulate(duffing, point=0.0, frequency_hz=1 / (2 * np.pi), voltage=0.1, periods=10**12)
    assert bool(result.settled) and result.amplitude_history_m.shape == (int(result.periods_used),)
    code, out, err = run("simulate", "--voltage", "1", "--periods", "1e10", "--json")
    assert code == 0 and json.loads(out)["settled"] is True, err


# --- item 10: one error line for unreadable files -----------------------------------------------

@pytest.mark.parametrize("kind", ["binary", "latin-1", "utf-16", "bom"])
def test_encodings(tmp_path, kind):
    text = dumps(default_system()) + "# café\n"
    data = {"binary": bytes(range(256)) * 4, "latin-1": text.encode("latin-1"),
            "utf-16": text.encode("utf-16"), "bom": b"\xef\xbb\xbf" + text.encode("utf-8")}[kind]
    path = tmp_path / "sys.toml"
    path.write_bytes(data)
    code, out, err = run("config", "check", path)
    if kind in ("utf-16", "bom"):
        assert code == 0 and load(path) == loads(text)
    else:
        assert code == 2 and str(path) in one_error_line(err)


def test_bad_plot_name_is_refused_before_computing(tmp_path):
    code, out, err = run("modes", "--plot", tmp_path / "x.txt")
    assert code == 2 and ".png" in one_error_line(err)
    assert not (tmp_path / "x.txt").exists()


def test_huge_csv_amplitude_is_one_line(tmp_path):
    path = tmp_path / "d.csv"
    path.write_text("voltage_V,frequency_Hz,amplitude_mm,point_mm\n10,15.58,1e300,370\n20,15.58,1,370\n")
    code, out, err = run("identify", path, "--fit", "d31_2")
    assert code == 2 and "d.csv:2" in one_error_line(err)


# --- items 12-14: files ------------------------------------------------------------------------

def test_report_never_replaces_its_input(tmp_path, paper_file, monkeypatch):
    monkeypatch.chdir(paper_file.parent)
    before = paper_file.read_text()
    code, out, err = run("report", "system.toml", "--out", ".", "--no-progress", "--force")
    assert code == 2 and "holds the input" in one_error_line(err)
    assert paper_file.read_text() == before


def test_report_replaces_an_earlier_report_whole(tmp_path, monkeypatch):
    import piezobeam.report as report

    monkeypatch.setattr(report, "builtin_steps", lambda: (Step("fine", "Fine", _ok),))
    out = tmp_path / "r"
    assert run("report", "--out", out, "--no-progress")[0] == 0
    first = (out / "summary.json").read_text()
    code, _, err = run("report", "--out", out, "--no-progress")
    assert code == 2 and "--force" in one_error_line(err)
    assert (out / "summary.json").read_text() == first

    def interrupted(ctx):
        raise KeyboardInterrupt

    steps = (Step("fine", "Fine", _ok), Step("stop", "Stop", interrupted))
    monkeypatch.setattr(report, "builtin_steps", lambda: steps)
    code, _, err = run("report", "--out", out, "--no-progress", "--force")
    assert code == 130 and (out / "summary.json").read_text() == first  # the old report, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]             # no partial folder left
    monkeypatch.setattr(report, "builtin_steps", lambda: (Step("other", "Other", _ok),))
    assert run("report", "--out", out, "--no-progress", "--force")[0] == 0
    assert list(json.loads((out / "summary.json").read_text())["steps"]) == ["other"]
    (out / "notes.txt").write_text("mine")
    code, _, err = run("report", "--out", out, "--no-progress", "--force")
    assert code == 2 and "not a report folder" in one_error_line(err)


def test_outputs_are_not_overwritten_without_force(tmp_path, paper_file):
    plot = tmp_path / "f.png"
    plot.write_bytes(b"old")
    code, _, err = run("modes", "--plot", plot)
    assert code == 2 and "--force" in one_error_line(err) and plot.read_bytes() == b"old"
    assert run("modes", "--plot", plot, "--force")[0] == 0 and plot.read_bytes() != b"old"
    csv = tmp_path / "s.csv"
    csv.write_text("keep")
    code, _, err = run("synth", "--voltage-range", "1", "2", "--count", "2", "--out", csv)
    assert code == 2 and csv.read_text() == "keep"
    code, _, err = run("synth", paper_file, "--voltage-range", "1", "2", "--count", "2", "--out", paper_file,
                       "--force")
    assert code == 2 and "is an input" in one_error_line(err)
    data = tmp_path / "d.csv"
    assert run("synth", "--voltage-range", "1", "2", "--count", "3", "--out", data, "--noise", "0")[0] == 0
    code, _, err = run("identify", data, "--fit", "d31_2", "--write-config", data, "--force")
    assert code == 2 and "is an input" in one_error_line(err)


def test_rom_export_never_replaces_its_input(paper_file):
    before = paper_file.read_text()
    code, _, err = run("rom", "export", paper_file, "--out", paper_file, "--force")
    assert code == 2 and "is an input" in one_error_line(err)
    assert paper_file.read_text() == before


# --- item 15: the library's public boundary --------------------------------------------------

@pytest.mark.timeout(60)  # a guard against a hang: exact_modes(system, 10**6) must not start searching
def test_library_validates_its_arguments():
    from piezobeam.hb import SingleModeOscillator, amplitude_vs_voltage
    from piezobeam.modal import exact_modes
    from piezobeam.rom import reduced_model

    system = default_system()
    cases = [
        (lambda: exact_modes(system, 10**6), "count"),
        (lambda: exact_modes("beam.toml", 5), "load"),
        (lambda: exact_modes(system, True), "count"),
        (lambda: reduced_model(system, modes=(0, 0)), "once"),
        (lambda: reduced_model(system, modes=(1.5,)), "integers"),
        (lambda: reduced_model(system, modes=()), "modes"),
        (lambda: amplitude_vs_voltage(SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0), omega=1.0,
                                      voltages=np.array([])), "non-empty"),
    ]
    for call, match in cases:
        with pytest.raises(PiezobeamError, match=match):
            call()


# --- item 16: small things --------------------------------------------------------------------

def test_sweep_rate_that_leaves_no_sweep_is_refused():
    code, _, err = run("simulate", "--voltage", "1", "--sweep", "14", "17", "--rate", "1e9")
    assert code == 2 and "--rate" in one_error_line(err)


@pytest.mark.timeout(60)  # a guard against a hang
def test_sweep_that_would_run_for_hours_is_refused_at_once(monkeypatch):
    import piezobeam.integrate

    def integrating(*args, **kwargs):
        raise AssertionError("the sweep was started")

    monkeypatch.setattr(piezobeam.integrate, "sweep", integrating)
    code, _, err = run("simulate", "--voltage", "1", "--sweep", "1e-3", "1e5", "--rate", "1000")
    assert code == 2 and "steps in all" in one_error_line(err)


def test_options_beyond_physics_are_refused():
    for args in (("response", "--voltage", "1", "--frequency", "1e300"), ("response", "--voltage", "1e300"),
                 ("response", "--voltage", "1", "--point", "1e300 m")):
        code, _, err = run(*args)
        assert code == 2 and "physical range" in one_error_line(err)


def test_environment_can_show_tracebacks_for_debugging(monkeypatch):
    monkeypatch.setenv("PIEZOBEAM_TRACEBACK", "1")
    with pytest.raises(PiezobeamError):
        CliRunner().invoke(cli, ["response", "--voltage", "1", "--point", "2 m"], catch_exceptions=False)
    assert os.environ["PIEZOBEAM_TRACEBACK"] == "1"


def test_closed_pipe_ends_quietly():
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "piezobeam.cli.main", "modes", "-n", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the first line, as with `| head -0`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and err.strip() == "", err
