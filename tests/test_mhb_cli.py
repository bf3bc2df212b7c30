"""``frf``, ``response`` and ``backbone`` on the steady-state engine: JSON, reduced-model files, refusals.

References that the engine does not produce: the single-harmonic Duffing amplitude equation
solved here by numpy, the exact free period of the Duffing oscillator (elliptic integral),
and the single-harmonic polynomial (31) of ``piezobeam.hb`` on the paper's set-up.
"""

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize
import scipy.special

import piezobeam.mhb
from piezobeam.cli.main import main

DUFFING = (Path(__file__).parents[1] / "examples" / "duffing.toml").read_text(encoding="utf-8")
TWO_PI = 2 * math.pi
POINT_KEYS = {"frequency_hz", "voltage_v", "amplitude_m", "harmonics_m", "peak_m", "stable"}


@pytest.fixture(scope="module")
def duffing(tmp_path_factory):
    path = tmp_path_factory.mktemp("rom") / "duffing.toml"
    path.write_text(DUFFING)
    return str(path)


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def run_json(capsys, *args):
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    assert "NaN" not in out and "Infinity" not in out
    return json.loads(out)


def _h1_residual(omega, amplitude, voltage=1.0):
    """The single-harmonic amplitude equation of q'' + 0.05 q' + q + 0.1 q^3 = 0.18 U cos(Omega t)."""
    return ((1 - omega**2) * amplitude + 0.075 * amplitude**3) ** 2 + (0.05 * omega * amplitude) ** 2 \
        - (0.18 * voltage) ** 2


def _h1_fold(omega, amplitude):
    """(Omega, A) where the single-harmonic curve has a vertical tangent, by Newton from a guess."""
    h = 1e-6

    def equations(z):
        w, a = z
        da = (_h1_residual(w, a + h) - _h1_residual(w, a - h)) / (2 * h)
        return [_h1_residual(w, a), da]
    return scipy.optimize.fsolve(equations, [omega, amplitude], xtol=1e-13)


def test_frf_json_path_in_continuation_order_with_the_duffing_folds(capsys, duffing):
    lo, hi = 0.5 / TWO_PI, 1.6 / TWO_PI
    out = run_json(capsys, "frf", duffing, "--harmonics", 7, "--band", lo, hi, "--voltage", 1)
    assert out["success"] is True and out["harmonics"] == 7 and out["model"] == "file"
    path = out["path"]
    assert all(set(p) >= POINT_KEYS and len(p["harmonics_m"]) == 8 for p in path)
    f = np.array([p["frequency_hz"] for p in path])
    a = np.array([p["amplitude_m"] for p in path])
    assert f[0] == pytest.approx(lo, rel=1e-12) and f[-1] == pytest.approx(hi, rel=1e-12)
    # continuation order: consecutive points are close in (f, A) although f turns back twice
    assert np.max(np.hypot(np.diff(f) / (hi - lo), np.diff(a) / a.max())) < 0.2
    assert np.count_nonzero(np.diff(np.sign(np.diff(f)))) == 2
    folds = [b for b in out["bifurcations"] if b["kind"] == "fold"]
    assert len(folds) == 2 and set(folds[0]) == {"kind", "frequency_hz", "voltage_v", "amplitude_m"}
    # the unstable points are exactly those between the two folds (the middle branch)
    stable = np.array([p["stable"] for p in path])
    turning = np.flatnonzero(np.diff(np.sign(np.diff(f)))) + 1
    assert not stable[turning[0] + 1: turning[1]].any() and stable[: turning[0]].all()
    assert stable[turning[1] + 1:].all()
    # odd harmonics only; harmonic 3 a few per cent of harmonic 1 at the top
    top = path[int(np.argmax(a))]
    assert max(top["harmonics_m"][0::2]) < 1e-12 and 0.01 < top["harmonics_m"][3] / top["amplitude_m"] < 0.03


def test_frf_harmonics_1_folds_solve_the_duffing_amplitude_equation(capsys, duffing):
    out = run_json(capsys, "frf", duffing, "--harmonics", 1, "--band", 0.5 / TWO_PI, 1.6 / TWO_PI,
                   "--voltage", 1)
    folds = [b for b in out["bifurcations"] if b["kind"] == "fold"]
    assert len(folds) == 2
    for b in folds:
        omega, amp = TWO_PI * b["frequency_hz"], b["amplitude_m"]
        ref = _h1_fold(omega, amp)
        assert omega == pytest.approx(ref[0], rel=1e-8) and amp == pytest.approx(ref[1], rel=1e-6)
    for p in out["path"]:
        scale = 0.18**2
        assert abs(_h1_residual(TWO_PI * p["frequency_hz"], p["amplitude_m"])) < 1e-10 * scale


def test_response_reports_every_state_at_the_given_voltages(capsys, duffing):
    omega = 1.3
    out = run_json(capsys, "response", duffing, "--harmonics", 1, "--frequency", omega / TWO_PI,
                   "--voltage", 3, "--voltage", 0.5, "--voltage", 6)
    assert [p["voltage_v"] for p in out["points"]] == [3.0, 0.5, 6.0]
    assert [b["kind"] for b in out["bifurcations"]] == ["fold", "fold"]
    u = [p["voltage_v"] for p in out["path"]]
    assert u[0] == 0.0 and u[-1] == pytest.approx(6.0, rel=1e-12)
    for p in out["points"]:
        # roots of the amplitude equation, a cubic in A^2
        c = 1 - omega**2
        roots = np.roots([0.075**2, 2 * c * 0.075, c**2 + (0.05 * omega) ** 2, -(0.18 * p["voltage_v"]) ** 2])
        ref = np.sort(np.sqrt(roots[(abs(roots.imag) < 1e-12) & (roots.real > 0)].real))
        np.testing.assert_allclose(p["amplitude_m"], ref, rtol=1e-9)
    assert out["points"][0]["stable"] == [True, False, True]
    assert out["points"][1]["stable"] == [True] and out["points"][2]["stable"] == [True]


def test_harmonics_1_on_the_paper_set_up_matches_the_polynomial_frf(capsys):
    poly = run_json(capsys, "frf", "--band", 15, 16, "--voltage", 100, "--points", 200)
    mhb = run_json(capsys, "frf", "--harmonics", 1, "--band", 15, 16, "--voltage", 100)
    assert mhb["convention"] == poly["convention"] and mhb["point_m"] == pytest.approx(poly["point_m"])
    folds = sorted((b["frequency_hz"], b["amplitude_m"]) for b in mhb["bifurcations"] if b["kind"] == "fold")
    # the path from the linear start meets the two jumps of the resonant branch (the polynomial's
    # third, at 15.31 Hz, lies on a detached branch)
    jumps = sorted((j["frequency_hz"], j["from_m"]) for j in poly["jumps"] if j["frequency_hz"] > 15.4)
    assert len(folds) == len(jumps) == 2
    for (f, a), (fj, aj) in zip(folds, jumps):
        assert f == pytest.approx(fj, rel=1e-9) and a == pytest.approx(aj, rel=1e-7)
    # the peak of the path is one of the polynomial's steady states at its frequency
    a = [p["amplitude_m"] for p in mhb["path"]]
    top = mhb["path"][int(np.argmax(a))]
    states = run_json(capsys, "response", "--frequency", top["frequency_hz"], "--voltage", 100)["points"][0]
    assert min(abs(np.array(states["amplitude_m"]) / top["amplitude_m"] - 1)) < 1e-9
    strain = top["peak_strain"]
    assert strain == pytest.approx(max(states["peak_strain"]), rel=1e-9)


def test_backbone_converges_to_the_exact_duffing_period(capsys, duffing):
    out = run_json(capsys, "backbone", duffing, "--mode", 1, "--harmonics", 7, "--amplitude-max", 2.0)
    assert out["path"][-1]["amplitude_m"] == pytest.approx(2.0, rel=1e-12)
    assert all(p["stable"] is None and p["voltage_v"] == 0.0 for p in out["path"])
    for p in out["path"]:
        A = p["peak_m"]  # the amplitude max |q| of the free motion
        m = 0.1 * A**2 / (2 * (1 + 0.1 * A**2))
        exact = (math.pi / 2) * math.sqrt(1 + 0.1 * A**2) / scipy.special.ellipk(m)
        assert TWO_PI * p["frequency_hz"] == pytest.approx(exact, rel=1e-7)


def test_an_exported_reduced_model_gives_the_ritz_path(capsys, tmp_path):
    rom = tmp_path / "beam2.toml"
    assert main(["rom", "export", "--modes", "2", "--out", str(rom)]) == 0
    capsys.readouterr()
    args = ("--harmonics", 3, "--band", 15.3, 15.8, "--voltage", 100)
    from_file = run_json(capsys, "frf", rom, *args)
    ritz = run_json(capsys, "frf", "--modes", 2, *args)
    assert from_file["model"] == "file" and ritz["model"] == "ritz"
    assert len(from_file["path"]) == len(ritz["path"])
    for p, q in zip(from_file["path"], ritz["path"]):
        assert p["frequency_hz"] == pytest.approx(q["frequency_hz"], rel=1e-9)
        assert p["amplitude_m"] == pytest.approx(q["amplitude_m"], rel=1e-7)
        assert p["stable"] == q["stable"]


@pytest.mark.parametrize("args, fragment", [
    (("frf", "{rom}", "--voltage", 1, "--modes", 2), "--modes needs a beam"),
    (("frf", "{rom}", "--voltage", 1, "--fem"), "--fem needs a beam"),
    (("response", "{rom}", "--voltage", 1, "--point", "0.2"), "--point needs a beam"),
    (("backbone", "{rom}", "--amplitude-max", 1, "--convention", "paper"), "--convention needs a beam"),
    (("frf", "--voltage", 1, "--modes", 2, "--fem"), "--modes and --fem"),
    (("frf", "--voltage", 1, "--elements", 20), "--elements"),
    (("frf", "--voltage", 1, "--harmonics", 0), "--harmonics"),
    (("response", "--voltage", 1, "--harmonics", "many"), "--harmonics"),
    (("frf", "--voltage", 1, "--harmonics", 3, "--band", 16, 15), "--band"),
    (("frf", "--voltage", 1, "--harmonics", 3, "--points", 50), "--points"),
    (("backbone", "{rom}", "--amplitude-max", 1, "--mode", 2), "--mode"),
    (("response", "{rom}", "--voltage", 0, "--harmonics", 3), "--voltage"),
])
def test_bad_options_are_one_line_and_exit_2(capsys, duffing, args, fragment):
    code, out, err = run(capsys, *(a.format(rom=duffing) if isinstance(a, str) else a for a in args))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("error:") and fragment in err, err


def test_a_path_that_ends_early_is_a_warning_and_in_the_json(capsys, duffing, monkeypatch):
    monkeypatch.setattr(piezobeam.mhb, "frequency_response",
                        functools.partial(piezobeam.mhb.frequency_response, max_steps=5))
    args = ("frf", duffing, "--harmonics", 3, "--band", 0.08, 0.25, "--voltage", 1)
    code, out, err = run(capsys, *args)
    assert code == 0 and err.startswith("warning: the path ended early (max_steps)")
    data = run_json(capsys, *args)
    assert data["success"] is False and data["ending"] == "max_steps" and "5 steps" in data["message"]
    assert data["status"] == "max_steps" and data["result_status"] == "not_converged" and len(data["path"]) == 6


def test_text_output_and_plot(capsys, duffing, tmp_path):
    png = tmp_path / "frf.png"
    code, out, err = run(capsys, "frf", duffing, "--harmonics", 3, "--band", 0.08, 0.25, "--voltage", 1,
                         "--plot", png)
    assert code == 0 and "fold" in out and "H = 3" in out and png.stat().st_size > 0
    code, out, err = run(capsys, "response", duffing, "--harmonics", 3, "--frequency", 1.3 / TWO_PI,
                         "--voltage", 3, "--voltage", 6)
    assert code == 0 and out.count("stable") >= 3 and "unstable" in out


def test_fem_states_between_path_points_equal_a_path_that_ends_there(capsys):
    args = ("response", "--fem", "--harmonics", 1, "--frequency", 15.5)
    both = run_json(capsys, *args, "--voltage", 10, "--voltage", 50)
    alone = run_json(capsys, *args, "--voltage", 10)
    assert both["model"] == "fem" and both["path"][-1]["voltage_v"] == pytest.approx(50.0, rel=1e-12)
    landed = alone["path"][-1]
    assert landed["voltage_v"] == pytest.approx(10.0, rel=1e-12)
    state = both["points"][0]
    assert len(state["amplitude_m"]) == 1 and state["stable"] == [True]
    assert state["amplitude_m"][0] == pytest.approx(landed["amplitude_m"], rel=1e-8)
    assert state["peak_strain"][0] == pytest.approx(landed["peak_strain"], rel=1e-8)


def test_harmonics_auto_raises_h_until_the_highest_share_is_small(capsys, duffing):
    out = run_json(capsys, "frf", duffing, "--harmonics", "auto", "--band", 0.5 / TWO_PI, 1.6 / TWO_PI,
                   "--voltage", 1)
    assert out["harmonics_converged"] is True and out["highest_harmonic_share"] <= 1e-3
    assert out["harmonics"] >= 3 and "harmonics auto" in out["message"]
    assert all(len(p["harmonics_m"]) == out["harmonics"] + 1 for p in out["path"])
    # the same H given explicitly gives the same path
    fixed = run_json(capsys, "frf", duffing, "--harmonics", out["harmonics"], "--band", 0.5 / TWO_PI,
                     1.6 / TWO_PI, "--voltage", 1)
    assert [p["amplitude_m"] for p in fixed["path"]] == pytest.approx([p["amplitude_m"] for p in out["path"]],
                                                                       rel=1e-12)


def test_frf_jumps_are_the_engines_jump_destinations(capsys, duffing):
    """The glue: --jumps prints jump_destinations (checked against the balance in test_mhb_jumps)."""
    from piezobeam.mhb import frequency_response, jump_destinations
    from piezobeam.mhb.models import read_reduced_model

    band = (0.5 / TWO_PI, 1.6 / TWO_PI)
    args = ("frf", duffing, "--harmonics", 5, "--band", *band, "--voltage", 1)
    plain = run_json(capsys, *args)
    assert plain["jumps"] == [] and plain["jumps_computed"] is False
    out = run_json(capsys, *args, "--jumps")
    assert out["jumps_computed"] is True
    assert [(j["sweep"], j["direction"]) for j in out["jumps"]] == [("up", "down"), ("down", "up")]
    model = read_reduced_model(duffing)
    ref = jump_destinations(frequency_response(model, voltage=1.0, band_hz=band, harmonics=5), model)
    for j, r in zip(out["jumps"], ref):
        assert j["to_m"] == pytest.approx(r.to_m, rel=1e-9) and j["stable"] is True
        assert j["from_m"] == pytest.approx(r.from_m, rel=1e-12)
