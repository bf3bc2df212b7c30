"""Geometric non-linearity: the system-file option and its errors, and the steady-state adapter
of the rate-dependent (longitudinal inertia) terms against complex-step derivatives."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import ConfigError, PiezobeamError
from piezobeam.geometry import with_geometry
from piezobeam.mhb.models import ritz_model
from piezobeam.rom import reduced_model
from piezobeam.system import Beam, default_system, dumps, loads

FILE = """
[beam]
length = "400 mm"
width = "25 mm"
thickness = "3 mm"
density = "7800 kg/m^3"
youngs_modulus = "208.9 GPa"
left = "{left}"
right = "{right}"
geometry = "{geometry}"
"""


def _beam(left, right, geometry):
    return Beam(0.4, 0.025, 0.003, 7800.0, 2.089e11, left=left, right=right, geometry=geometry)


@pytest.mark.parametrize("left, right, geometry, words", [
    ("clamped", "free", "stretching", "both ends held axially"),
    ("free", "pinned", "stretching", "left end is free"),
    ("clamped", "clamped", "inextensible", "neither end is free"),
    ("pinned", "sliding", "inextensible", "neither end is free"),
    ("clamped", "free", "large", "unknown beam theory 'large'"),
])
def test_undefined_theory_is_one_error_naming_the_option(left, right, geometry, words):
    with pytest.raises(ConfigError, match="beam.geometry") as err:
        _beam(left, right, geometry)
    assert words in str(err.value)
    with pytest.raises(ConfigError) as err:
        loads(FILE.format(left=left, right=right, geometry=geometry), source="beam.toml")
    assert str(err.value).startswith("beam.toml: beam.geometry: ")


def test_free_free_beam_has_no_axial_support():
    with pytest.raises(ConfigError, match="both ends are free"):
        _beam("free", "free", "inextensible")


@pytest.mark.parametrize("left, right, geometry", [
    ("clamped", "clamped", "stretching"), ("pinned", "pinned", "stretching"), ("clamped", "pinned", "stretching"),
    ("clamped", "free", "inextensible"), ("free", "clamped", "inextensible"), ("clamped", "free", "linear"),
])
def test_defined_theories_load_and_round_trip(left, right, geometry):
    system = loads(FILE.format(left=left, right=right, geometry=geometry))
    assert system.beam.geometry == geometry
    text = dumps(system)
    assert ("geometry" in text) == (geometry != "linear")
    assert loads(text).beam == system.beam


@pytest.mark.parametrize("command", [["config", "check"], ["modes"]])
def test_command_line_prints_one_line(tmp_path, capsys, command):
    from piezobeam.cli.main import main

    path = tmp_path / "beam.toml"
    path.write_text(FILE.format(left="clamped", right="free", geometry="stretching"))
    assert main([*command, str(path)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "beam.geometry" in lines[0] and "Traceback" not in err


def test_solvers_without_the_terms_refuse_them():
    """The finite elements are geometrically linear, and the fixed-step integrator has no
    longitudinal inertia: both say so instead of dropping the terms."""
    from piezobeam.fem import FEModel
    from piezobeam.integrate._coefficients import pack

    system = with_geometry(default_system(), "inextensible")
    with pytest.raises(ConfigError, match="beam.geometry"):
        FEModel.from_system(system)
    with pytest.raises(PiezobeamError, match="mhb.simulate"):
        pack(reduced_model(system, modes=(0,)))


@pytest.fixture(scope="module")
def inertia_model():
    system = with_geometry(default_system(), "inextensible")
    return ritz_model(reduced_model(system, modes=(0, 1, 2)), point=0.37)


def _samples(model, count=5, seed=2):
    rng = np.random.default_rng(seed)
    scale = 5e-3 / np.abs(model.output)
    q = rng.normal(size=(count, model.n)) * scale
    return q, rng.uniform(-100, 100, count), q * 90.0 * rng.normal(size=q.shape), \
        q * 8e3 * rng.normal(size=q.shape)


def test_inertia_force_matches_the_reduced_model(inertia_model):
    """The adapter's force: the ReducedModel's internal force less K q, plus the longitudinal
    inertia N[m, i, k, l] p_i (p_k a_l + v_k v_l) written out here from its definition (the
    adapter evaluates it through ReducedModel.inertia_force, which is checked the same way)."""
    model = inertia_model
    q, u, v, a = _samples(model)
    rom = model.rom
    inertia = np.einsum("mikl,Ni,Nk,Nl->Nm", rom.inertia, q, q, a) \
        + np.einsum("mikl,Ni,Nk,Nl->Nm", rom.inertia, q, v, v)
    np.testing.assert_allclose(rom.inertia_force(q, v, a), inertia, rtol=1e-12, atol=1e-12 * np.abs(inertia).max())
    expected = rom.internal_force(q, u) - q @ rom.stiffness.T + inertia
    assert model.rates == 2 and model.degree == 3
    assert np.allclose(model.force(q, u, v, a), expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("which", ["q", "v", "a"])
def test_jacobians_are_exact(inertia_model, which):
    model = inertia_model
    q, u, v, a = _samples(model)
    args = {"q": q, "v": v, "a": a}
    h, n = 1e-30, model.n
    dense = np.empty((q.shape[0], n, n))
    for col in range(n):
        stepped = dict(args)
        stepped[which] = args[which] + 1j * h * np.eye(n)[col]
        dense[:, :, col] = model.force(stepped["q"], u, stepped["v"], stepped["a"]).imag / h
    rows, cols = model.pattern
    if which == "q":
        got = model.force_jacobian(q, u, v, a)
    else:
        got = model.force_rate_jacobian(q, u, v, a)[0 if which == "v" else 1]
    want = dense[:, rows, cols]
    assert np.allclose(got, want, rtol=1e-10, atol=1e-12 * np.abs(want).max())


def test_linear_and_stretching_models_keep_the_old_protocol():
    linear = ritz_model(reduced_model(default_system(), modes=(0,)), point=0.37)
    assert linear.rates == 0 and linear.rom.inertia is None
    s = default_system()
    clamped = with_geometry(replace(s, beam=replace(s.beam, right="clamped")), "stretching")
    stretching = ritz_model(reduced_model(clamped, modes=(0,)), point=0.2)
    assert stretching.rates == 0


def _free_cantilever(modes=(0, 1, 2)):
    """The paper's cantilever, material law linear, inextensible, undamped."""
    from piezobeam.geometry import material_linear
    from piezobeam.system import Damping

    system = replace(with_geometry(material_linear(default_system()), "inextensible"), damping=Damping())
    return ritz_model(reduced_model(system, modes=modes), point=0.37)


@pytest.mark.slow
def test_backbone_states_are_periodic_orbits_of_the_time_integration():
    """Mode 2 of the cantilever at 15 mm, where the longitudinal inertia softens it by over
    1 %: one period of scipy's DOP853 on M a + D v + K q + force(q, u, v, a) = 0 (acceleration by
    Newton) from the balance state returns to it; a linear or a stiffness-only model would not."""
    from piezobeam.mhb import backbone
    from piezobeam.mhb.simulate import monodromy, orbit_start

    model = _free_cantilever()
    bb = backbone(model, mode=1, harmonics=9, amplitude_max=15e-3)
    assert bb.success and bb.amplitude_m[-1] == pytest.approx(15e-3, rel=1e-6)
    f = float(bb.frequency_hz[-1])
    f0 = float(bb.frequency_hz[0])
    assert f / f0 - 1 < -0.01
    state = orbit_start(bb.coefficients[-1], omega=2 * np.pi * f)
    end, _ = monodromy(model, frequency_hz=f, voltage=0.0, state=state)
    # The phase condition starts at rest (v = 0): velocities are measured against omega |q|.
    q_scale = np.abs(state[: model.n]).max()
    scale = np.concatenate([np.full(model.n, q_scale), np.full(model.n, 2 * np.pi * f * q_scale)])
    assert np.max(np.abs(end - state) / scale) < 1e-6
    # The same state one period at the linear frequency's neighbour is far from periodic.
    off, _ = monodromy(model, frequency_hz=f0, voltage=0.0, state=state)
    assert np.max(np.abs(off - state) / scale) > 1e-2


@pytest.mark.slow
def test_forced_balance_agrees_with_time_integration():
    """The paper's cantilever with its material law and the inextensible beam, 100 V at
    15.55 Hz: the harmonic-1 and -3 amplitudes of the balance equal those of 30 integrated
    periods started from the balance state (stable, so it stays)."""
    from piezobeam.mhb import voltage_response
    from piezobeam.mhb.simulate import orbit_start, simulate

    system = with_geometry(default_system(), "inextensible")
    model = ritz_model(reduced_model(system, modes=(0, 1)), point=0.37)
    path = voltage_response(model, frequency_hz=15.55, voltage_max=100.0, harmonics=7)
    assert path.success and path.voltage_v[-1] == pytest.approx(100.0) and path.stable[-1]
    state = orbit_start(path.coefficients[-1], omega=2 * np.pi * 15.55)
    run = simulate(model, frequency_hz=15.55, voltage=100.0, periods=30, initial=state, harmonics=3)
    assert run.success
    assert run.harmonics_m[1] == pytest.approx(path.harmonics_m[-1, 1], rel=1e-6)
    assert run.harmonics_m[3] == pytest.approx(path.harmonics_m[-1, 3], rel=1e-3, abs=1e-4 * run.harmonics_m[1])


@pytest.mark.parametrize("mode", [0, 1])
def test_single_mode_backbone_is_the_first_order_one(mode):
    """Uniform cantilever (l = EI = rho A = 1), one shape function: at a tip amplitude of 1 % of
    the length the balance's backbone shift equals (3 K3 / (8 K) - N / (4 M)) A^2, the
    one-harmonic balance of p'' + w0^2 p + K3 p^3 + N (p^2 p'' + p p'^2) = 0, to 1 %; the sign
    of the inertia terms decides mode 2."""
    from piezobeam.mhb import backbone
    from piezobeam.system import PiezoBeam

    beam = Beam(1.0, 1.0, 1.0, 1.0, 12.0, left="clamped", right="free", geometry="inextensible")
    rom = reduced_model(PiezoBeam(beam), modes=(mode,))
    model = ritz_model(rom, point=1.0)
    bb = backbone(model, mode=0, harmonics=7, amplitude_max=0.01)
    a = 0.01 / abs(model.output[0])
    c = 3 * rom.cubic[0, 0, 0, 0] / (8 * rom.stiffness[0, 0]) - rom.inertia[0, 0, 0, 0] / (4 * rom.mass[0, 0])
    shift = bb.frequency_hz[-1] / bb.frequency_hz[0] - 1
    assert shift == pytest.approx(c * a ** 2, rel=0.01)
    assert (shift > 0) == (mode == 0)


def test_exports_and_identification_refuse_the_inertia_terms(tmp_path):
    from piezobeam.identify.coefficients import _diagonal
    from piezobeam.mhb.models.file import export_reduced_model

    system = with_geometry(default_system(), "inextensible")
    rom = reduced_model(system, modes=(0,))
    with pytest.raises(PiezobeamError, match="inextensible"):
        export_reduced_model(rom, 0.37, tmp_path / "model.toml")
    assert not (tmp_path / "model.toml").exists()
    with pytest.raises(PiezobeamError, match="inextensible"):
        _diagonal(system, (0,), None)


def test_existing_commands_read_the_option(tmp_path, capsys):
    """`piezobeam backbone FILE --modes 3` on a file with geometry = "inextensible" gives the
    library's backbone of that model; the single-mode path says why it cannot."""
    import json

    from piezobeam.cli.main import main
    from piezobeam.mhb import backbone

    system = with_geometry(default_system(), "inextensible")
    path = tmp_path / "beam.toml"
    path.write_text(dumps(system))
    args = ["backbone", str(path), "--mode", "2", "--amplitude-max", "1 mm", "--harmonics", "5"]
    assert main([*args, "--modes", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = backbone(ritz_model(reduced_model(system, modes=(0, 1, 2)), point=0.37), mode=1,
                        harmonics=5, amplitude_max=1e-3)
    last = out["path"][-1] if "path" in out else out["backbone"]["path"][-1]
    assert last["frequency_hz"] == pytest.approx(float(expected.frequency_hz[-1]), rel=1e-9)
    assert main(args) == 2
    assert "--modes N" in capsys.readouterr().err


def test_a_solver_that_passes_no_rates_gets_a_clear_error(inertia_model):
    q, u, _, _ = _samples(inertia_model)
    for method in (inertia_model.force, inertia_model.force_jacobian):
        with pytest.raises(PiezobeamError, match="rates = 2"):
            method(q, u)
