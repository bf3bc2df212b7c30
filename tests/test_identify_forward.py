"""The forward model: coefficient templates, frequency scale, peaks, branches, derivatives."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.hb import SingleModeOscillator, harmonic_balance
from piezobeam.identify import Curve, synthesize
from piezobeam.identify.coefficients import CoefficientTemplates, nonlinear_scalars, scale_stiffness
from piezobeam.identify.forward import nearest_branch, peak_response, root_sensitivity
from piezobeam.identify.parameters import ParameterSpace
from piezobeam.identify.problem import Problem
from piezobeam.identify.statistics import central_jacobian
from piezobeam.modal import exact_modes
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, paper_to_consistent


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_templates_reproduce_reduced_models(system, modal, convention):
    system = system.with_convention(convention)
    templates = CoefficientTemplates.build(system, "PIC151", (0, 1), modal)
    mat = system.material("PIC151")
    trial = replace(mat, youngs_modulus_1=3e14, youngs_modulus_2=-2e18, d31_1=1e-6, d31_2=0.05)
    changed = replace(system.with_materials(trial), damping=replace(system.damping, alpha=0.3, beta=1e-5))
    co = templates.coefficients(nonlinear_scalars(trial), 0.3, 1e-5)
    for k in (0, 1):
        rom = reduced_model(changed, modes=(0, 1), modal=modal)
        assert co[k].eps1 == pytest.approx(rom.cubic[k, k, k, k], rel=1e-10)
        assert co[k].g == pytest.approx(rom.parametric_quadratic[k, k, k], rel=1e-10)
        assert co[k].c == pytest.approx(rom.stiffness[k, k], rel=1e-12)
        assert co[k].d == pytest.approx(rom.damping[k, k], rel=1e-12)
        assert co[k].f == pytest.approx(rom.forcing[k], rel=1e-12)
        # symmetric layout: the E1 and gamma1 terms cancel
        assert abs(co[k].q) <= 1e-9 * abs(co[k].eps1) * np.max(np.abs(modal.shapes(0.2, 2)))
    assert templates.natural_frequencies()[0] == pytest.approx(modal.omega[0], rel=1e-6)


def test_frequency_scale_changes_only_the_linear_stiffness(system, modal):
    s = 1.013
    scaled = scale_stiffness(system, s)
    base = reduced_model(system, modes=(0,), modal=modal)
    new = reduced_model(scaled, modes=(0,), modal=modal)
    assert new.stiffness[0, 0] == pytest.approx(s * s * base.stiffness[0, 0], rel=1e-12)
    for name in ("mass", "forcing", "cubic", "parametric_quadratic"):
        assert np.allclose(getattr(new, name), getattr(base, name), rtol=1e-10, atol=0)
    assert exact_modes(scaled, 1).omega[0] == pytest.approx(s * modal.omega[0], rel=1e-8)
    m0, m1 = system.material("PIC151"), scaled.material("PIC151")
    assert (m1.gamma0, m1.gamma2) == pytest.approx((m0.gamma0, m0.gamma2), rel=1e-12)


def test_peak_is_the_top_of_the_harmonic_balance_curve():
    """The peak (top quartic) lies on the steady states of eq. (31) and is the highest of
    them on a fine frequency grid around it."""
    co = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0, g=0.3)
    U = np.array([0.002, 0.005, 0.01])
    a, w = peak_response(co, U)
    for ak, wk, u in zip(a, w, U):
        at_peak = harmonic_balance(co, omega=[wk], voltage=u).modal_amplitude[0]
        assert np.nanmin(np.abs(at_peak - ak)) <= 1e-6 * ak
        grid = wk * (1 + np.linspace(-2e-2, 2e-2, 2001))
        highest = np.nanmax(harmonic_balance(co, omega=grid, voltage=u).modal_amplitude)
        assert highest <= ak * (1 + 1e-9)
        assert highest >= ak * (1 - 1e-6)
    # softening: the peak moves down in frequency as the drive grows
    assert w[2] < w[1] < w[0] < 1.0
    assert peak_response(co, np.array([0.0]))[0][0] == 0.0


def test_nearest_branch_prefers_stable_branches():
    branches = np.array([[1.0, 2.0, 3.0], [1.0, np.nan, np.nan], [np.nan] * 3])
    stable = np.array([[True, False, True], [False, False, False], [False] * 3])
    got = nearest_branch(branches, stable, np.array([2.1, 5.0, 1.0]))
    assert got[0] == 3.0 and got[1] == 1.0 and np.isnan(got[2])


@pytest.mark.parametrize("kind", ["balance", "peak"])
def test_root_sensitivity_matches_finite_differences(kind):
    co = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0, g=0.2)
    w, U = np.array([0.99, 1.0, 1.02]), np.array([0.002, 0.005, 0.01])

    def roots(k):
        if kind == "peak":
            return peak_response(k, U)[0] ** 2
        states = harmonic_balance(k, omega=w, voltage=U)
        return states.modal_amplitude[:, 0] ** 2

    dX = root_sensitivity(kind, co, roots(co), w, U)
    for i, name in enumerate(("d", "c", "eps1", "g")):
        h = 1e-6 * abs(getattr(co, name))
        fd = (roots(replace(co, **{name: getattr(co, name) + h}))
              - roots(replace(co, **{name: getattr(co, name) - h}))) / (2 * h)
        assert np.allclose(dX[:, i], fd, rtol=1e-6)


def test_problem_jacobian_matches_finite_differences(system, modal):
    f1 = modal.frequencies_hz[0]
    curves = (synthesize(system, np.linspace(5, 80, 12), frequency_hz=0.995 * f1, point=0.37, noise=0.0, modal=modal),
              synthesize(system, np.linspace(5, 80, 8), point=0.37, noise=0.0, kind="backbone", mode=2,
                         modal=modal))
    problem = Problem.build(system, curves, modal=modal)
    space = ParameterSpace.build(system, "PIC151", ("youngs_modulus_2", "d31_2", "alpha", "beta"),
                                 problem.strain_reference, modal.omega[0], frequency_scale=1.0)
    x = space.x0 * np.array([1.1, 0.9, 1.2, 0.8, 1.0]) + np.array([0, 0, 0, 0, 0.001])
    J = problem.jacobian(space, x)
    fd = central_jacobian(problem.residual_function(space), x, *space.x_bounds, step=1e-7)
    assert np.allclose(J, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())


def test_synthetic_curve_follows_the_branch_up_in_voltage(system, modal):
    f1 = modal.frequencies_hz[0]
    curve = synthesize(system, np.linspace(1, 100, 40), frequency_hz=f1, point=0.37, noise=0.0, modal=modal)
    assert curve.mode == 1 and np.all(np.diff(curve.amplitude) > 0)
    noisy = synthesize(system, np.linspace(1, 100, 40), frequency_hz=f1, point=0.37, noise=0.01, seed=3, modal=modal)
    rel = noisy.amplitude / curve.amplitude - 1
    assert 0.005 < np.std(rel) < 0.02
    sweep = synthesize(system, 60.0, frequency_hz=np.linspace(0.97 * f1, 1.01 * f1, 60), point=0.37, noise=0.0,
                       kind="sweep", modal=modal)
    jump = np.argmax(np.abs(np.diff(sweep.amplitude)))
    assert sweep.amplitude[jump + 1] > 1.5 * sweep.amplitude[jump]  # softening: jumps up on sweep-up


def test_paper_and_converted_parameters_predict_the_same_curve(system, modal):
    consistent = system.with_convention("consistent").with_materials(
        paper_to_consistent(system.material("PIC151")))
    f1 = modal.frequencies_hz[0]
    a = synthesize(system, np.linspace(5, 100, 10), frequency_hz=f1, point=0.37, noise=0.0, modal=modal)
    b = synthesize(consistent, np.linspace(5, 100, 10), frequency_hz=f1, point=0.37, noise=0.0, modal=modal)
    assert np.allclose(a.amplitude, b.amplitude, rtol=1e-9)


def test_a_solver_can_be_plugged_in(system, modal, standin_solver):
    duffing_solver = standin_solver
    f1 = modal.frequencies_hz[0]
    ours = synthesize(system, np.linspace(5, 100, 6), frequency_hz=0.99 * f1, point=0.37, noise=0.0, modal=modal,
                      solver=duffing_solver)
    theirs = synthesize(system, np.linspace(5, 100, 6), frequency_hz=0.99 * f1, point=0.37, noise=0.0, modal=modal)
    assert np.allclose(ours.amplitude, theirs.amplitude, rtol=1e-8)
    assert isinstance(ours, Curve)


def test_templates_give_oscillators_and_unvalidated_values(system, modal):
    templates = CoefficientTemplates.build(system, "PIC151", (0, 1), modal)
    mu = nonlinear_scalars(system.material("PIC151"))
    co = templates.coefficients(mu, 0.15, 3e-6, 1.01)
    values = templates.values(mu, 0.15, 3e-6, 1.01)
    assert list(values) == [f.name for f in fields(SingleModeOscillator)]
    for i, k in enumerate((0, 1)):
        assert type(co[k]) is SingleModeOscillator
        assert {n: getattr(co[k], n) for n in values} == {n: float(v[i]) for n, v in values.items()}
    assert co[0].natural_frequency == pytest.approx(1.01 * modal.omega[0], rel=1e-6)
    # negative damping is no oscillator, but the affine map itself is defined there
    assert np.all(templates.values(mu, -0.1, 0.0)["d"] < 0)
    with pytest.raises(PiezobeamError, match="damping must not be negative"):
        templates.coefficients(mu, -0.1, 0.0)


def test_coefficient_jacobian_at_zero_damping(system, modal):
    f1 = modal.frequencies_hz[0]
    curve = synthesize(system, np.linspace(5, 80, 6), frequency_hz=0.99 * f1, point=0.37, noise=0.0, modal=modal)
    problem = Problem.build(system, curve, modal=modal)
    undamped = replace(system, damping=replace(system.damping, alpha=0.0, beta=0.0))
    space = ParameterSpace.build(undamped, "PIC151", ("alpha", "beta"), problem.strain_reference,
                                 modal.omega[0])
    dtheta = problem.coefficient_jacobian(space, space.x0)[0]  # steps below alpha = beta = 0
    m, c = problem.templates.mass[0], problem.templates.stiffness[0]
    assert dtheta[0] == pytest.approx([m * space.scale[0], c * space.scale[1]], rel=1e-8)
    assert np.all(dtheta[1:] == 0.0)


@pytest.mark.parametrize("noise", [-0.01, 1.0, 1e9, float("nan")])
def test_synthesize_rejects_noise_outside_zero_to_one(system, modal, noise):
    with pytest.raises(PiezobeamError, match="0 <= noise < 1"):
        synthesize(system, [10.0, 20.0], frequency_hz=15.58, point=0.37, noise=noise, modal=modal)


def test_robust_losses_give_the_derivative_of_scipys_rho():
    from piezobeam.identify import LOSSES, fit
    from piezobeam.identify.statistics import ROBUST_LOSSES, irls_weights

    # rho(z) of every loss scipy.optimize.least_squares documents (its public API); the
    # weights are rho'(z), here by central differences of those formulas
    documented = {"linear": lambda z: z, "soft_l1": lambda z: 2 * (np.sqrt(1 + z) - 1),
                  "huber": lambda z: np.where(z <= 1, z, 2 * np.sqrt(z) - 1),
                  "cauchy": np.log1p, "arctan": np.arctan}
    assert LOSSES == tuple(ROBUST_LOSSES) and set(LOSSES) == set(documented)
    r = np.array([-3.0, -0.5, 0.0, 0.2, 0.9, 4.0]) * 0.05
    z = (r / 0.05) ** 2
    h = 1e-6 * np.maximum(z, 1e-3)
    for name, loss in ROBUST_LOSSES.items():
        rho = documented[name]
        expected = (rho(z + h) - rho(np.maximum(z - h, 0.0))) / (z + h - np.maximum(z - h, 0.0))
        assert np.allclose(loss(z), expected, rtol=1e-6), name
        assert np.array_equal(irls_weights(r, name, 0.05), loss(z))
    with pytest.raises(PiezobeamError, match="unknown loss 'l2'"):
        fit(default_system(), synthesize(default_system(), [10.0, 20.0], frequency_hz=15.0), ["d31_2"], loss="l2")
