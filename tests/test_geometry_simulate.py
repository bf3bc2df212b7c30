"""``piezobeam simulate`` with geometric non-linearity: the time integration against the
multi-harmonic balance of the same Ritz model (docs/geometry.md).

Stretching is polynomial stiffness and runs in the fixed-step integrator; the inextensible
beam's longitudinal inertia goes through the generic integrator (balance-seeded shooting,
piezobeam.geometry.orbit)."""

import json
from dataclasses import replace

import pytest

from piezobeam.cli.main import main
from piezobeam.geometry import material_linear, with_geometry
from piezobeam.mhb import voltage_response
from piezobeam.mhb.models import ritz_model
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, dumps


def _write(tmp_path, system):
    path = tmp_path / "beam.toml"
    path.write_text(dumps(system))
    return path


def _run(capsys, args):
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def _balance(system, modes, hz, volts, point):
    model = ritz_model(reduced_model(system, modes=range(modes)), point=point)
    path = voltage_response(model, frequency_hz=hz, voltage_max=volts, harmonics=7, stability=False,
                            bifurcations=False)
    assert path.success
    return path.harmonics_m[-1]


def test_inextensible_cantilever_orbit_is_the_balance(tmp_path, capsys):
    """The paper's cantilever near its first resonance, two modes, 50 V: the shooting orbit of
    the time integration and a 7-harmonic balance agree in the fundamental and the third
    harmonic; the third harmonic is not a rounding (the material's cubic)."""
    system = with_geometry(default_system(), "inextensible")
    path = _write(tmp_path, system)
    out = _run(capsys, ["simulate", str(path), "--voltage", "50", "--frequency", "15.5", "--modes", "2", "--json"])
    expected = _balance(system, 2, 15.5, 50.0, system.default_point)
    assert out["amplitude_m"] == pytest.approx(expected[1], rel=1e-7)
    assert out["harmonics"]["3"] == pytest.approx(expected[3], rel=1e-4)
    assert out["harmonics"]["3"] > 1e-5 * out["amplitude_m"]          # 2e-5 of the fundamental
    assert out["stable"] is True and out["settled"] is True


def test_inextensible_sweep_is_one_clear_error(tmp_path, capsys):
    path = _write(tmp_path, with_geometry(default_system(), "inextensible"))
    assert main(["simulate", str(path), "--voltage", "10", "--sweep", "14", "16"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "inextensible" in err[0]


@pytest.mark.slow
def test_stretching_clamped_clamped_time_integration_is_the_balance(tmp_path, capsys):
    """The paper's patches on a clamped-clamped beam, one face (the neutral axis shifts, so the
    stretching adds quadratic and cubic stiffness), material law linear (Table 2's d31^(1)
    alone, on one face, runs away -- docs/paper-notes.md): the fixed-step RK4 integration, settled to
    1e-8, against the balance at 50 V near the first resonance; the geometric hardening is
    visible (the amplitude differs from the geometrically linear model's)."""
    base = material_linear(default_system())
    system = replace(base, beam=replace(base.beam, right="clamped", geometry="stretching"),
                     patches=tuple(replace(p, faces="top") for p in base.patches))
    path = _write(tmp_path, system)
    hz = 97.0
    args = ["simulate", str(path), "--voltage", "50", "--frequency", str(hz), "--point", "200 mm",
            "--start", "harmonic-balance", "--tol", "1e-8", "--json"]
    out = _run(capsys, args)
    expected = _balance(system, 1, hz, 50.0, 0.2)
    linear = _balance(with_geometry(system, "linear"), 1, hz, 50.0, 0.2)
    assert out["amplitude_m"] == pytest.approx(expected[1], rel=1e-5)
    assert out["harmonics"]["2"] == pytest.approx(expected[2], rel=1e-3)
    assert abs(expected[1] / linear[1] - 1) > 1e-3
