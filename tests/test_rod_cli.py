"""``piezobeam rod`` and ``config show --preset``: thin layers, JSON, one-line errors."""

import json

from click.testing import CliRunner

from piezobeam.cli.main import cli
from piezobeam.rod import preset
from piezobeam.system import default_system, dumps, loads


def _run(*args):
    return CliRunner().invoke(cli, list(args))


def test_config_show_preset_roundtrips():
    result = _run("config", "show", "--preset", "pic181-rod")
    assert result.exit_code == 0
    assert loads(result.output) == preset("pic181-rod")


def test_rod_modes_and_admittance_json():
    modes = json.loads(_run("rod", "modes", "-n", "2", "--json").output)
    assert modes["supports"] == ["free", "free"] and len(modes["frequency_hz"]) == 2
    adm = json.loads(_run("rod", "admittance", "--json").output)
    assert abs(adm["coupling_ieee"] - adm["coupling_material"]) < 2e-6


def test_rod_command_on_a_beam_file(tmp_path):
    beam = tmp_path / "beam.toml"
    beam.write_text(dumps(default_system()))
    result = _run("rod", "modes", str(beam))
    assert result.exit_code == 2
    assert "beam.toml: rod: missing section: not a rod file" in result.output


def test_bad_rod_file_one_line(tmp_path):
    bad = tmp_path / "r.toml"
    bad.write_text('[rod]\nlength = "20 mm"\ndiameter = "3 mm"\nmaterial = "P"\nelectrodes = "top"\n'
                   '[materials.P]\ndensity = 7800\ncompliance_33E = 1.4e-11\nd33 = 2.6e-10\n'
                   'permittivity_33T = 1e-8\n')
    result = _run("rod", "admittance", str(bad))
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "r.toml: rod.electrodes: unknown face 'top'" in lines[0]


def test_plots_are_written(tmp_path):
    for sub, extra in (("modes", []), ("admittance", []), ("sweep", ["-n", "1", "-H", "3"])):
        out = tmp_path / f"{sub}.png"
        result = _run("rod", sub, *extra, "--plot", str(out))
        assert result.exit_code == 0, result.output
        assert out.stat().st_size > 1000


def test_rod_sweep_text_with_a_sweep_direction_without_points(monkeypatch):
    # a path that ends before the sweep down has a stable point: the text says so for that
    # direction instead of stopping on an empty argmax
    from dataclasses import replace

    import numpy as np

    import piezobeam.rod.sweep as rod_sweep

    real = rod_sweep.sweep

    def ended_early(*args, **kwargs):
        return replace(real(*args, **kwargs), down_index=np.zeros(0, int))

    monkeypatch.setattr(rod_sweep, "sweep", ended_early)
    result = _run("rod", "sweep", "-n", "1", "-H", "3")
    assert result.exit_code == 0, result.output
    assert "sweep down: no stable state on the path" in result.output
    assert "sweep up: largest amplitude" in result.output
