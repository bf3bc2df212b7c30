"""Newmark steady states of the FE model: linear limits, energy balance, the paper's set-up."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel, build_mesh, fe_modes, fe_response, harmonic_balance, harmonic_response
from piezobeam.modal import exact_modes
from piezobeam.system import default_system

F_TEST, U_TEST, X_OUT = 15.6, 20.0, 0.37  # just above the first resonance, single-valued


def linear_material(system):
    mat = system.materials[0]
    return system.with_materials(replace(mat, youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0))


@pytest.fixture(scope="module")
def paper_model():
    return FEModel.from_system(default_system())


@pytest.fixture(scope="module")
def paper_response(paper_model):
    return fe_response(paper_model, frequency_hz=F_TEST, voltage=U_TEST, point=X_OUT)


def linear_amplitude(model, omega, voltage=1.0, point=X_OUT):
    return abs(model.interpolation([point])[0] @ harmonic_response(model, omega=omega, voltage=voltage))


def test_linear_newmark_orbit_is_the_tustin_warped_harmonic_response():
    """Average acceleration on a periodic orbit = the linear response at (2/dt) tan(Omega dt / 2)."""
    model = FEModel.from_system(linear_material(default_system()))
    r = fe_response(model, frequency_hz=15.4, voltage=10.0, point=X_OUT, richardson=False)
    dt = 1 / 15.4 / r.steps_per_period
    warped = 2 / dt * np.tan(np.pi * 15.4 * dt)
    assert r.settled and r.amplitude_m == pytest.approx(linear_amplitude(model, warped, 10.0), rel=1e-8)
    assert r.harmonics["2"] < 1e-10 * r.amplitude_m and r.harmonics["3"] < 1e-10 * r.amplitude_m


def test_richardson_extrapolation_recovers_the_exact_in_time_linear_response():
    model = FEModel.from_system(linear_material(default_system()))
    r = fe_response(model, frequency_hz=15.4, voltage=10.0, point=X_OUT)
    exact = linear_amplitude(model, 2 * np.pi * 15.4, 10.0)
    assert abs(r.amplitude_m / exact - 1) < 5e-5
    assert r.time_step_error_m > 1e-3 * exact  # the raw 2N-step run is off by about 0.2 %


def test_start_from_rest_settles_on_the_steady_state_of_a_well_damped_beam():
    system = linear_material(default_system())
    system = replace(system, damping=replace(system.damping, alpha=30.0))
    model = FEModel.from_system(system)
    r = fe_response(model, frequency_hz=15.4, voltage=10.0, point=X_OUT, start="rest", richardson=False)
    dt = 1 / 15.4 / r.steps_per_period
    warped = 2 / dt * np.tan(np.pi * 15.4 * dt)
    assert r.settled and 5 < r.periods < 60
    assert r.amplitude_m == pytest.approx(linear_amplitude(model, warped, 10.0), rel=2e-4)


def test_energy_balance_of_the_steady_state(paper_response):
    """Electrical work per period = Rayleigh dissipation per period."""
    r = paper_response
    assert r.input_energy > 0
    assert abs(r.input_energy / r.dissipated_energy - 1) < 1e-3


def test_energy_balance_is_exact_for_the_linear_scheme():
    model = FEModel.from_system(linear_material(default_system()))
    r = fe_response(model, frequency_hz=15.5, voltage=5.0, point=X_OUT, richardson=False)
    assert abs(r.input_energy / r.dissipated_energy - 1) < 1e-8


def test_paper_mesh_nonlinear_steady_state_near_the_first_resonance(paper_model, paper_response):
    """15.6 Hz, 20 V on the paper's 13 elements: about 10 % below the linear response."""
    r = paper_response
    assert r.success and r.settled
    # the same FE model solved by a five-harmonic balance (exact in time)
    hb = harmonic_balance(paper_model, omega=2 * np.pi * F_TEST, voltage=U_TEST, harmonics=5)
    assert r.amplitude_m == pytest.approx(hb.amplitude(X_OUT), rel=5e-4)
    linear = linear_amplitude(paper_model, 2 * np.pi * F_TEST, U_TEST)
    assert 0.85 < r.amplitude_m / linear < 0.95
    # symmetric layout: no even harmonics; a small third harmonic from the cubic terms
    assert r.harmonics["2"] < 1e-6 * r.amplitude_m
    assert 1e-6 < r.harmonics["3"] / r.amplitude_m < 1e-3  # regression pin (bounds on own output)
    assert r.peak_m == pytest.approx(r.amplitude_m, rel=2e-3)
    assert 2e-5 < r.peak_strain < 1e-4  # regression pin, with the physics beside it:
    # the peak strain is the largest |w''| over the patch and the period times the outer fibre
    # distance h_b / 2 + h_c, here from the balance's curvature
    xs = np.linspace(0.165, 0.235, 2001)
    curvature = paper_model.interpolation(xs, 2) @ hb.coefficients.T
    t = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    w2 = curvature[:, [0]] + sum(curvature[:, [2 * h - 1]] * np.cos(h * t) + curvature[:, [2 * h]] * np.sin(h * t)
                                 for h in range(1, hb.harmonics + 1))
    assert r.peak_strain == pytest.approx(np.max(np.abs(w2)) * (0.0015 + 0.001), rel=1e-2)


def test_paper_mesh_steady_state_against_the_mesh_converged_balance(paper_response):
    """Balances on meshes (5, 3, 5) k converge at O(h^4) (successive differences / 16);
    Richardson's limit of k = 2, 4 is the reference the paper mesh's time integration
    meets to its discretisation error (2e-4) plus the time-step remainder (< 5e-4)."""
    system = default_system()
    amplitudes = []
    for k in (1, 2, 4):
        model = FEModel(system, build_mesh(system, patch_elements=3 * k, other_elements=10 * k))
        steady = harmonic_balance(model, omega=2 * np.pi * F_TEST, voltage=U_TEST, harmonics=5)
        amplitudes.append(steady.amplitude(X_OUT))
    a1, a2, a4 = amplitudes
    assert 12 < (a1 - a2) / (a2 - a4) < 20
    limit = (16 * a4 - a2) / 15
    assert abs(a1 / limit - 1) < 2e-4
    assert paper_response.amplitude_m == pytest.approx(limit, rel=6e-4)


def test_the_test_point_is_single_valued(paper_model):
    """Balances continued up and down in frequency at 20 V meet at 15.6 Hz."""
    amplitudes = []
    for sweep in (np.arange(15.30, 15.61, 0.05), np.arange(15.90, 15.59, -0.05)):
        hb = None
        for f in sweep:
            hb = harmonic_balance(paper_model, omega=2 * np.pi * f, voltage=U_TEST, start=hb)
            assert hb.success
        amplitudes.append(hb.amplitude(X_OUT))
    assert amplitudes[0] == pytest.approx(amplitudes[1], rel=1e-8)


def test_past_the_peak_of_the_moment_curvature_law_the_integration_reports_why(paper_model):
    r = fe_response(paper_model, frequency_hz=15.58, voltage=100.0, point=X_OUT, richardson=False, periods=3,
                    start="linear")
    assert not r.success and np.isnan(r.amplitude_m)
    assert "past its peak" in r.message


@pytest.mark.parametrize("kwargs, match", [
    ({"frequency_hz": -1.0}, "frequency must be positive"),
    ({"voltage": -5.0}, "must not be negative"),
    ({"point": 0.5}, "point: 0.5 m lies outside the beam"),
    ({"point": float("nan")}, "outside the beam"),
    ({"point": "tip"}, "expected a position"),
    ({"point": [0.1, 0.2]}, "expected one position"),
    ({"steps_per_period": 4}, "steps per period"),
    ({"elements": 40}, "meshed already"),
    ({"periods": 0}, "periods"),
])
def test_bad_input_is_a_piezobeam_error(paper_model, kwargs, match):
    args = {"frequency_hz": 15.0, "voltage": 1.0, "point": X_OUT} | kwargs
    with pytest.raises(PiezobeamError, match=match):
        fe_response(paper_model, **args)


def test_default_frequency_is_the_first_fe_natural_frequency(paper_model):
    r = fe_response(paper_model, frequency_hz=None, voltage=0.0, point=X_OUT, richardson=False)
    assert r.frequency_hz == fe_modes(paper_model, count=1).frequencies_hz[0]
    assert r.frequency_hz == pytest.approx(exact_modes(paper_model.system, 1).frequencies_hz[0], rel=1e-6)
    assert r.amplitude_m == 0.0 and r.settled


def test_plot_draws(paper_response):
    fig = paper_response.plot_overview()
    assert len(fig.axes) == 2


def test_free_free_beam_settles_with_its_rigid_modes_left_alone():
    s = default_system()
    system = replace(s, beam=replace(s.beam, left="free", right="free"), allow_rigid_modes=True)
    model = FEModel.from_system(system)
    r = fe_response(model, frequency_hz=1.01 * 106.7418, voltage=10.0, point=X_OUT)
    assert r.success and r.settled and r.start.success
    assert r.amplitude_m > 0 and abs(r.input_energy / r.dissipated_energy - 1) < 1e-4


def test_plot_marks_the_reported_amplitude_without_an_axis_offset(paper_response):
    fig = paper_response.plot_overview()
    fig.canvas.draw()
    right = fig.axes[1]
    assert right.yaxis.get_major_formatter().get_offset() == ""
    levels = [line.get_ydata()[0] for line in right.get_lines()[1:]]
    assert levels == pytest.approx([1e3 * paper_response.amplitude_m])
    low, high = right.get_ylim()
    assert low < 1e3 * paper_response.history[-1] < high
    assert "(mm)" in right.get_ylabel() and "(s)" in fig.axes[0].get_xlabel()


def test_unknown_start_is_a_piezobeam_error(paper_model):
    with pytest.raises(PiezobeamError, match="unknown start 'still'"):
        fe_response(paper_model, frequency_hz=15.0, voltage=1.0, point=X_OUT, start="still")


@pytest.mark.parametrize("voltage", [10.0, 50.0])
def test_start_from_rest_settles_on_the_balance_started_steady_state(voltage):
    """A sudden load on the paper's coarse mesh: the first steps stay small (no spurious root).

    Ten times the paper's mass-proportional damping, so that the transient from rest decays
    in some 150 periods instead of 1600; the sudden start is the same.
    """
    from dataclasses import replace

    from piezobeam.system import Damping

    system = default_system()
    damped = replace(system, damping=Damping(10 * system.damping.alpha, system.damping.beta))
    model = FEModel.from_system(damped)
    options = dict(richardson=False, steps_per_period=200, tol=1e-6)
    hb = fe_response(model, frequency_hz=15.4, voltage=voltage, point=X_OUT, **options)
    rest = fe_response(model, frequency_hz=15.4, voltage=voltage, point=X_OUT, start="rest", periods=3000, **options)
    assert rest.success and rest.settled and hb.settled, rest.message
    assert rest.amplitude_m == pytest.approx(hb.amplitude_m, rel=2e-4)
    assert rest.peak_strain == pytest.approx(hb.peak_strain, rel=2e-4)
