"""Numerics of the compiled RK4: agreement with scipy, order by step halving, energy balance."""

import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.integrate import simulate
from piezobeam.integrate.examples import single_mode
from piezobeam.rom import ReducedModel

DUFFING = dict(m=1.0, d=0.08, c=1.0, f=1.0, eps1=0.4)
F_HZ = 0.9 / (2 * np.pi)
U0 = 0.3


def duffing_rhs(t, y, m=1.0, d=0.08, c=1.0, f=1.0, eps1=0.4):
    p, v = y
    return [v, (f * U0 * np.cos(2 * np.pi * F_HZ * t) - d * v - c * p - eps1 * p**3) / m]


def fixed_periods(model, periods, steps, initial=None):
    """The state after exactly ``periods`` periods (no settling test: ``tol=None``)."""
    r = simulate(model, point=0.0, frequency_hz=F_HZ, voltage=U0, periods=periods, steps_per_period=steps,
                 tol=None, initial=initial)
    assert not r.settled and r.success and np.all(r.periods_used == periods)
    assert "fixed count" in str(r.message)
    return r


def test_agrees_with_solve_ivp_on_duffing():
    periods = 40
    y0 = [0.5, -0.2]
    ours = fixed_periods(single_mode(**DUFFING), periods, 512, initial=y0)
    ref = solve_ivp(duffing_rhs, (0.0, periods / F_HZ), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=True)
    np.testing.assert_allclose(ours.final_state, ref.y[:, -1], rtol=1e-8, atol=1e-9)
    # the whole last period, sample by sample
    np.testing.assert_allclose(ours.displacement_m, ref.sol(ours.time[()])[0], atol=1e-8)


def test_fourth_order_by_step_halving():
    model = single_mode(**DUFFING)
    states = [fixed_periods(model, 20, n, initial=[0.5, 0.0]).final_state for n in (24, 48, 96, 192)]
    diffs = [np.linalg.norm(a - b) for a, b in zip(states, states[1:])]
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    np.testing.assert_allclose(orders, 4.0, atol=0.15)


def test_default_steps_resolve_a_lightly_damped_resonance():
    """Q = 500 at resonance: the default step is within 1e-6 of the step-halved result."""
    model = single_mode(d=0.002, c=1.0, f=1.0, eps1=-2e-3)
    kw = dict(tol=1e-10, periods=20000)
    coarse = simulate(model, point=0.0, frequency_hz=0.159, voltage=1e-3, **kw)
    fine = simulate(model, point=0.0, frequency_hz=0.159, voltage=1e-3,
                    steps_per_period=2 * coarse.steps_per_period, **kw)
    assert coarse.settled and fine.settled
    assert abs(coarse.amplitude_m / fine.amplitude_m - 1) < 1e-6


def energy_model():
    """Two coupled modes with every term of eq. (25); K2 and K3 fully symmetric (a potential)."""
    rng = np.random.default_rng(3)
    a2 = rng.normal(size=(2, 2, 2))
    k2 = sum(a2.transpose(p) for p in [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)])
    a3 = 0.05 * rng.normal(size=(2, 2, 2, 2)) + 2.0 * np.einsum("ij,kl->ijkl", np.eye(2), np.eye(2))
    k3 = sum(a3.transpose(p) for p in itertools.permutations(range(4))) / 24  # a convex quartic
    m = np.array([[1.0, 0.1], [0.1, 0.8]])
    k = np.array([[1.0, 0.2], [0.2, 2.5]])
    g2 = rng.normal(size=(2, 2, 2))
    phi = np.array([1.0, 0.4])
    return ReducedModel(m, 0.05 * m + 0.02 * k, k, np.array([1.0, -0.3]), 0.1 * k2, k3,
                        0.05 * rng.normal(size=(2, 2)), 0.05 * (g2 + g2.transpose(0, 2, 1)),
                        lambda x, derivative=0: np.repeat(phi[:, None], np.size(x), 1))


def test_energy_balance_over_a_steady_period():
    """int U p'^T (F + G1 p + G2[p,p]) dt = int p'^T D p' dt over a steady period."""
    model = energy_model()
    r = simulate(model, point=0.0, frequency_hz=0.2, voltage=0.4, tol=1e-12, periods=3000, steps_per_period=512)
    assert r.settled
    p, v = r.modal_coordinates[()], r.modal_velocities[()]
    u = 0.4 * np.cos(2 * np.pi * 0.2 * r.time[()])
    force = (model.forcing + p @ model.parametric_linear.T
             + np.einsum("kij,ti,tj->tk", model.parametric_quadratic, p, p))
    power_in = np.mean(u * np.einsum("tk,tk->t", v, force))
    dissipated = np.mean(np.einsum("tk,kl,tl->t", v, model.damping, v))
    assert dissipated > 0
    assert power_in == pytest.approx(dissipated, rel=1e-8)
