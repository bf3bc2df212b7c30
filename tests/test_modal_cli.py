"""``piezobeam modes``: table, JSON, plot and bad input."""

import json

import pytest
from click.testing import CliRunner

from piezobeam.cli.main import cli, main
from piezobeam.system import default_system, dumps


def run(args):
    return CliRunner().invoke(cli, ["modes", *args])


def test_table_lists_the_modes():
    result = run(["--count", "3"])
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    assert lines[0].split()[:2] == ["mode", "f"]
    assert len(lines) == 4
    assert lines[1].split()[:2] == ["1", "15.577485"]


def test_json_output():
    result = run(["--count", "4", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["count"] == 4 and data["system"] == "default"
    assert len(data["frequencies_hz"]) == len(data["omega_rad_s"]) == 4
    assert abs(data["frequencies_hz"][0] - 15.5775) < 1e-3


def test_plot_writes_png(tmp_path):
    path = tmp_path / "modes.png"
    result = run(["-n", "3", "--plot", str(path)])
    assert result.exit_code == 0, result.output
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 1000


def test_system_file_with_rigid_modes(tmp_path):
    text = dumps(default_system()).replace('left = "clamped"', 'left = "free"')
    text = text.replace("[beam]\n", "[beam]\nallow_rigid_modes = true\n")
    path = tmp_path / "free.toml"
    path.write_text(text)
    result = run([str(path), "--count", "3", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["system"] == str(path)
    assert data["frequencies_hz"][:2] == [0.0, 0.0] and data["frequencies_hz"][2] > 0
    table = run([str(path), "--count", "3"])
    assert table.output.count("rigid-body") == 2


@pytest.mark.parametrize("value", ["0", "-2", "two", "1.5"])
def test_count_must_be_a_positive_integer(value):
    result = run(["--count", value])
    assert result.exit_code == 2
    assert "--count" in result.output


def test_library_errors_print_without_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(dumps(default_system()).replace('right = "free"', 'right = "welded"'))
    assert main(["modes", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "welded" in err and "Traceback" not in err
