"""Newmark time integration of the FE model with the non-linear material damping
(strain_damping_2, rate_damping_3; docs/damping.md): the step's exact tangent, the discrete
energy balance per cycle, the settled amplitude against the FE steady state of the engine and
the Ritz time integration, and the second order of the trapezoidal rule."""

from dataclasses import replace

import numpy as np
import pytest
from test_fem_damping import amplitude, newton

from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel, fe_response, harmonic_balance
from piezobeam.fem.newmark import Newmark, warped_frequency
from piezobeam.fem.steady import Run
from piezobeam.hb import mode_oscillator
from piezobeam.integrate import harmonic_balance_start, simulate
from piezobeam.mhb.models import fem_model
from piezobeam.rom import reduced_model
from piezobeam.system import default_system

X_OUT, VOLTAGE = 0.37, 30.0


def lossy(z2=3e13, z3=1e12, alpha=None):
    """The consistent paper set-up, material law linear, with the two loss terms."""
    system = default_system().with_convention("consistent")
    mat = replace(system.material("PIC151"), youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0,
                  strain_damping_2=z2, rate_damping_3=z3)
    system = system.with_materials(mat)
    if alpha is not None:
        system = replace(system, damping=replace(system.damping, alpha=alpha))
    return system


SYSTEM = lossy()
F1 = mode_oscillator(SYSTEM, 0, X_OUT).natural_frequency_hz


def engine_amplitude(model, omega, voltage):
    """The amplitude of Newton's solution of the engine's balance (three harmonics, exact in time)."""
    return amplitude(*newton(model, omega, voltage))


@pytest.fixture(scope="module")
def model():
    return FEModel.from_system(SYSTEM)


@pytest.fixture(scope="module")
def resonance(model):
    return fe_response(model, frequency_hz=F1, voltage=VOLTAGE, point=X_OUT)


def test_the_step_tangent_is_exact(model):
    """dr/dq of one Newmark step, with the damping's d/dq and d/dv (through gamma / (beta dt)),
    against differences of the step residual."""
    assert model.material_damping is not None
    run = Run(model, 2 * np.pi * F1, VOLTAGE, X_OUT, 200)
    nm: Newmark = run.newmark
    q0, v0, a0 = harmonic_balance(model, frequency_hz=F1, voltage=VOLTAGE).state(0.0)
    q, _, _ = nm.step(q0, v0, a0, 0.0)
    t = nm.dt
    assert np.abs(nm.residual(q, t)).max() < 1e-8 * np.abs(nm.residual(q0, t)).max()
    band = nm.effective_tangent(q, t)
    dense = np.zeros((model.n, model.n))
    for j in range(model.n):
        for i in range(max(0, j - 3), min(model.n, j + 4)):
            dense[i, j] = band[6 + i - j, j]
    def central(j, h):
        step = np.zeros(model.n)
        step[j] = h
        return (nm.residual(q + step, t) - nm.residual(q - step, t)) / (2 * h)

    # the residual is cubic in q (the rate enters as gamma / (beta dt) q): the extrapolated
    # central difference (4 D(h / 2) - D(h)) / 3 is exact for it up to round-off
    h = 1e-5 * np.abs(q).max()
    for j in range(model.n):
        fd = (4 * central(j, h / 2) - central(j, h)) / 3
        np.testing.assert_allclose(dense[:, j], fd, rtol=1e-7, atol=1e-9 * np.abs(dense).max())
    # the damping's rate part is a visible share of the step's tangent
    rate = run._tangent(q, nm._kinematics(q, q0, v0, a0)[0], t)[1]
    assert nm._c1 * np.abs(rate).max() > 1e-3 * np.abs(band).max()


def test_energy_per_cycle_balances_the_voltage_input(resonance):
    """On resonance at 30 V: the voltage's work per cycle equals Rayleigh plus the non-linear loss
    (the trapezoidal rule's discrete balance; exact up to the settling for a linear material law),
    and the loss is a quarter of it, as the engine's balance of the same FE model says
    (5.601e-5 J of 2.220e-4 J, tests/test_fem_damping.py)."""
    r = resonance
    assert r.success and r.settled
    assert r.dissipated_energy == pytest.approx(r.input_energy, rel=1e-6)
    assert 0.2 < r.loss_energy / r.input_energy < 0.3
    assert r.loss_energy == pytest.approx(5.601e-5, rel=5e-3)


def test_settled_amplitude_against_the_fe_balance_and_the_ritz_time_integration(resonance):
    """The extrapolated Newmark amplitude against the engine's balance of the same FE model
    (exact in time) and against the 3-mode Ritz model integrated by RK4 with the same loss
    (which sits 2e-4 from the FE, its discretisation error, tests/test_fem_damping.py)."""
    a = resonance.amplitude_m
    omega = 2 * np.pi * F1
    balance = engine_amplitude(fem_model(FEModel.from_system(SYSTEM), point=X_OUT), omega, VOLTAGE)
    assert a == pytest.approx(balance, rel=5e-4)
    assert abs(a - balance) < resonance.time_step_error_m
    ritz = reduced_model(SYSTEM, modes=(0, 1, 2))
    start = harmonic_balance_start(ritz, frequency_hz=F1, voltage=VOLTAGE)
    rk4 = simulate(ritz, point=X_OUT, frequency_hz=F1, voltage=VOLTAGE, initial=start, tol=1e-7)
    assert rk4.settled
    assert a == pytest.approx(float(rk4.amplitude_m), rel=4e-4)
    assert float(rk4.amplitude_m) == pytest.approx(balance, rel=3e-4)
    lossless = engine_amplitude(fem_model(FEModel.from_system(lossy(0.0, 0.0)), point=X_OUT), omega, VOLTAGE)
    assert a < 0.8 * lossless                            # the loss is not a rounding


def test_second_order_in_the_time_step():
    """Below resonance (0.99 f1) with five times the non-linear loss's share of a better damped
    beam (alpha = 0.5 1/s, loss about 20 % of the dissipation): the error of the raw amplitude
    against the FE balance (five harmonics) falls four-fold per halving of dt, and the
    extrapolation (4 A_2N - A_N) / 3 removes it to 3e-4."""
    system = lossy(9e14, 3e13, alpha=0.5)
    model = FEModel.from_system(system)
    hz = 0.99 * mode_oscillator(system, 0, X_OUT).natural_frequency_hz
    exact = harmonic_balance(model, frequency_hz=hz, voltage=VOLTAGE, harmonics=5).amplitude(X_OUT)
    runs = [fe_response(model, frequency_hz=hz, voltage=VOLTAGE, point=X_OUT, steps_per_period=n, richardson=False,
                        tol=1e-7, max_time_step_error=1.0) for n in (50, 100, 200)]
    assert all(r.settled for r in runs)
    errors = np.array([r.amplitude_m / exact - 1 for r in runs])
    orders = np.log2(errors[:-1] / errors[1:])
    assert orders == pytest.approx([2.0, 2.0], abs=0.15)
    assert abs((4 * runs[2].amplitude_m - runs[1].amplitude_m) / 3 / exact - 1) < 3e-4
    for r in runs:
        assert 0.15 < r.loss_energy / r.input_energy < 0.25
        assert r.dissipated_energy == pytest.approx(r.input_energy, rel=3e-6)


def test_warped_frequency_takes_keywords_only():
    with pytest.raises(PiezobeamError, match="omega="):
        warped_frequency(1.0, 8)
    assert warped_frequency(omega=2.0, steps_per_period=8) == pytest.approx(2 * warped_frequency(
        omega=1.0, steps_per_period=8), rel=1e-15)
