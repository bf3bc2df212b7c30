"""``piezobeam fem modes`` and ``piezobeam fem response``."""

import json

import pytest
from click.testing import CliRunner

from piezobeam.cli.fem import command
from piezobeam.errors import PiezobeamError


def run(*args):
    return CliRunner().invoke(command, list(args))


def test_modes_json_on_the_paper_mesh():
    r = run("modes", "--json", "--count", "3")
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["elements"] == 13
    assert data["frequencies_hz"][0] == pytest.approx(15.5775, abs=1e-3)
    assert len(data["frequencies_hz"]) == 3


def test_modes_text_and_element_count():
    r = run("modes", "--elements", "40", "--count", "2")
    assert r.exit_code == 0 and "40 elements" in r.output and "99.87" in r.output


def test_response_json_has_the_ritz_response_fields():
    r = run("response", "--frequency", "15.6", "--voltage", "5", "--voltage", "20", "--json")
    assert r.exit_code == 0, r.output
    points = json.loads(r.output)["points"]
    assert [p["voltage_v"] for p in points] == [5.0, 20.0]
    p = points[1]
    assert set(p) >= {"voltage_v", "frequency_hz", "amplitude_m", "stable", "peak_m", "harmonics"}
    assert p["amplitude_m"][0] == pytest.approx(2.6487e-3, rel=5e-4)
    assert p["stable"] == [True] and set(p["harmonics"]) == {"1", "2", "3"}


def test_response_plot(tmp_path):
    out = tmp_path / "fe.png"
    r = run("response", "--frequency", "15.4", "--voltage", "2", "--voltage", "4", "--plot", str(out),
            "--no-richardson", "--convention", "consistent")
    assert r.exit_code == 0, r.output
    assert out.stat().st_size > 1000 and "convention consistent" in r.output


@pytest.mark.parametrize("args, match", [
    (("response", "--frequency", "-2", "--voltage", "1"), "frequency must be positive"),
    (("response", "--frequency", "15", "--voltage", "-1"), "must not be negative"),
    (("response", "--frequency", "15", "--voltage", "1", "--point", "450 mm"), "outside the beam"),
    (("response", "--frequency", "15", "--voltage", "1", "--elements", "2"), "cannot mesh 3 segments"),
    (("modes", "--elements", "2"), "cannot mesh 3 segments"),
    (("response", "--frequency", "15.58", "--voltage", "100", "--periods", "2", "--no-richardson"),
     "past its peak"),
])
def test_bad_input_raises_piezobeam_errors(args, match):
    r = run(*args)
    assert isinstance(r.exception, PiezobeamError)
    assert match in str(r.exception)
