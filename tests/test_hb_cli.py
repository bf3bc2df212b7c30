"""The ``response`` and ``frf`` commands: output, JSON, plots and bad input."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import piezobeam.cli.response as cli_response
from piezobeam.cli import frf as cli_frf
from piezobeam.errors import PiezobeamError
from piezobeam.hb import SingleModeOscillator, frequency_response, harmonic_balance
from piezobeam.hb.mode import ModeOscillator, _check_point, mode_oscillator
from piezobeam.system import default_system

DUFFING = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
SHAPE, STRAIN = -0.5, 1e-4
F_HZ = 1.1 / (2 * math.pi)  # three steady states at U0 = 0.05


@pytest.fixture
def duffing_mode(monkeypatch):
    """Replace the modal/Ritz step by a known oscillator (the point check stays real)."""
    def fake(system, mode, point):
        if mode > 2:
            raise PiezobeamError(f"mode {mode + 1} requested, but only 3 mode(s) were computed")
        return ModeOscillator(DUFFING, mode, _check_point(system, point), SHAPE, STRAIN,
                              1 / (2 * math.pi), system.convention)
    monkeypatch.setattr(cli_response, "mode_oscillator", fake)


def run(command, args):
    result = CliRunner().invoke(command, args)
    return result


def _json(result):
    assert result.exit_code == 0, result.output
    assert "NaN" not in result.output and "Infinity" not in result.output
    return json.loads(result.output)


def test_response_json_lists_every_branch(duffing_mode):
    out = _json(run(cli_response.command, ["--frequency", str(F_HZ), "--voltage", "0.05",
                                           "--voltage", "0.001", "--point", "370 mm", "--json"]))
    assert out["mode"] == 1 and out["convention"] == "paper" and out["point_m"] == pytest.approx(0.37)
    p = out["points"][0]
    ref = harmonic_balance(DUFFING, omega=1.1, voltage=0.05)
    assert p["voltage_v"] == 0.05 and p["frequency_hz"] == pytest.approx(F_HZ)
    np.testing.assert_allclose(p["amplitude_m"], abs(SHAPE) * ref.modal_amplitude[:3], rtol=1e-12)
    assert p["stable"] == [True, False, True]
    np.testing.assert_allclose(p["peak_strain"], STRAIN * ref.modal_amplitude[:3], rtol=1e-12)
    assert len(out["points"][1]["amplitude_m"]) == 1
    # the result protocol's core, as every command's JSON carries it (docs/json.md)
    assert (out["success"], out["status"], out["message"], out["voltages"]) == (True, "success", ref.message, 2)


def test_response_defaults_to_the_natural_frequency_and_prints_a_table(duffing_mode):
    res = run(cli_response.command, ["--voltage", "0.001"])
    assert res.exit_code == 0, res.output
    assert "mode 1" in res.output and "stable" in res.output and f"{1 / (2 * math.pi):.6g}" in res.output
    res = run(cli_response.command, ["--frequency", str(F_HZ), "--voltage", "0.05"])
    assert "unstable" in res.output and "(extrapolated)" in res.output


def test_response_reports_a_runaway_without_nan(monkeypatch):
    runaway = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.0, f=1.0, g=1.0)
    monkeypatch.setattr(cli_response, "mode_oscillator", lambda system, mode, point: ModeOscillator(
        runaway, 0, 0.37, 1.0, float("nan"), 0.16, "consistent"))
    res = run(cli_response.command, ["--voltage", "5", "--frequency", "0.1"])
    assert res.exit_code == 0 and "no bounded" in res.output and "nan" not in res.output.lower()
    out = _json(run(cli_response.command, ["--voltage", "5", "--frequency", "0.1", "--json"]))
    assert out["points"][0]["amplitude_m"] == []


def test_frf_json_has_branches_and_jumps(duffing_mode):
    band = [0.8 / (2 * math.pi), 1.5 / (2 * math.pi)]
    out = _json(run(cli_frf.command, ["--voltage", "0.05", "--band", *map(str, band), "--points", "200",
                                      "--json"]))
    ref = frequency_response(DUFFING, voltage=0.05, omega_band=(0.8, 1.5), points=200)
    assert len(out["frequency_hz"]) == 200
    assert [len(a) for a in out["amplitude_m"]] == list(ref.states.count)
    assert [len(s) for s in out["stable"]] == list(ref.states.count)
    assert [j["direction"] for j in out["jumps"]] == ["up", "down"]
    for j, r in zip(out["jumps"], ref.jumps):
        assert j["frequency_hz"] == pytest.approx(r.frequency_hz, rel=1e-12)
        assert j["from_m"] == pytest.approx(abs(SHAPE) * r.from_modal_amplitude)
        assert j["to_m"] == pytest.approx(abs(SHAPE) * r.to_modal_amplitude)
    res = run(cli_frf.command, ["--voltage", "0.05", "--band", *map(str, band)])
    assert res.exit_code == 0 and "jump up" in res.output and "jump down" in res.output


def test_plots_are_written(duffing_mode, tmp_path):
    for command, args in ((cli_response.command, ["--voltage", "0.05", "--voltage", "0.02"]),
                          (cli_frf.command, ["--voltage", "0.05"])):
        path = tmp_path / f"{command.name}.png"
        res = run(command, [*args, "--plot", str(path)])
        assert res.exit_code == 0, res.output
        assert path.stat().st_size > 1000


@pytest.mark.parametrize("command, args, needle", [
    (cli_response.command, ["--voltage", "-1"], "at least 0"),
    (cli_response.command, ["--voltage", "lots"], "cannot read"),
    (cli_response.command, ["--voltage", "1", "--frequency", "-5"], "greater than 0"),
    (cli_response.command, ["--voltage", "1", "--frequency", "0"], "greater than 0"),
    (cli_response.command, ["--voltage", "1", "--frequency", "fast"], "cannot read"),
    (cli_response.command, ["--voltage", "1", "--mode", "0"], "--mode"),
    (cli_response.command, ["--voltage", "1", "--point", "5 kg"], "dimension"),
    (cli_response.command, [], "--voltage"),
    (cli_frf.command, ["--voltage", "1", "--band", "17", "abc"], "cannot read"),
    (cli_frf.command, ["--voltage", "1", "--points", "1"], "--points"),
])
def test_bad_options_are_usage_errors(duffing_mode, command, args, needle):
    res = run(command, args)
    assert res.exit_code == 2 and needle in res.output
    assert "Traceback" not in res.output


@pytest.mark.parametrize("command, args, needle", [
    (cli_response.command, ["--voltage", "1", "--point", "450 mm"], "outside the beam"),
    (cli_response.command, ["--voltage", "1", "--point", "-0.1"], "outside the beam"),
    (cli_response.command, ["--voltage", "1", "--mode", "7"], "only 3 mode"),
    (cli_frf.command, ["--voltage", "1", "--band", "17", "14"], "FMIN must be below FMAX"),
])
def test_bad_values_raise_piezobeam_errors(duffing_mode, command, args, needle):
    res = run(command, args)
    assert isinstance(res.exception, PiezobeamError) and needle in str(res.exception)


def test_main_prints_errors_without_traceback(duffing_mode, capsys):
    from piezobeam.cli import main

    code = main.main(["response", "--voltage", "1", "--point", "2 m"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: point") and "Traceback" not in err


def test_mode_beyond_the_computed_modes_is_an_error():
    class TwoModes:
        omega = np.array([98.0, 614.0])
        frequencies_hz = omega / (2 * np.pi)

    with pytest.raises(PiezobeamError, match="only 2 mode"):
        mode_oscillator(default_system(), mode=2, modal=TwoModes())
    with pytest.raises(PiezobeamError, match="mode number"):
        mode_oscillator(default_system(), mode=-1)
    with pytest.raises(PiezobeamError, match="outside the beam"):
        mode_oscillator(default_system(), mode=0, point=0.5)


@pytest.mark.slow
def test_paper_setup_end_to_end():
    """The embedded set-up through exact modes and the Ritz model (no fakes)."""
    out = _json(run(cli_response.command, ["--voltage", "0.1", "--voltage", "1", "--voltage", "100",
                                           "--json"]))
    assert out["point_m"] == pytest.approx(0.37) and out["convention"] == "paper"
    assert 15.0 < out["natural_frequency_hz"] < 16.0  # measured: 15.58 Hz
    a01, a1, a100 = (p["amplitude_m"][0] for p in out["points"])
    assert a1 == pytest.approx(10 * a01, rel=1e-2)  # weak drive: linear
    assert a100 < 0.5 * 100 * a1  # 100 V: saturated far below the linear prediction
    assert 0 < out["points"][0]["peak_strain"][0] < out["points"][2]["peak_strain"][0]
    f0 = out["natural_frequency_hz"]
    frf = _json(run(cli_frf.command, ["--voltage", "100", "--band", str(0.9 * f0), str(1.05 * f0),
                                      "--points", "100", "--json"]))
    assert len(frf["frequency_hz"]) == 100 and frf["mode"] == 1
