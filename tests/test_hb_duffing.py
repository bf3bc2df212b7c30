"""Duffing oscillator (g = 0): closed forms, jump points, and stability against Floquet theory."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from piezobeam.hb import (
    SingleModeOscillator,
    backbone,
    balance_polynomial,
    free_backbone,
    frequency_response,
    harmonic_balance,
)

HARD = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
SOFT = SingleModeOscillator(m=2.0, d=0.03, c=3.0, eps1=-0.2, f=0.5)


@pytest.mark.parametrize("osc", [HARD, SOFT])
def test_peak_lies_on_the_backbone(osc):
    """Single-harmonic peak: Omega^2 = omega0^2 + 3/4 (eps1/m) A^2 - d^2/(2 m^2), exactly."""
    w0 = osc.natural_frequency
    b = backbone(osc, voltages=[0.002, 0.005, 0.01, 0.02], omega_band=(0.7 * w0, 1.3 * w0))
    A = b.peak_modal_amplitude
    closed = w0**2 + 0.75 * osc.eps1 / osc.m * A**2 - osc.d**2 / (2 * osc.m**2)
    np.testing.assert_allclose(b.peak_omega**2, closed, rtol=1e-12)
    np.testing.assert_allclose(free_backbone(osc, A) ** 2, w0**2 + 0.75 * osc.eps1 / osc.m * A**2,
                               rtol=1e-14)
    # the peak is the largest amplitude on a dense grid
    grid = np.linspace(0.7 * w0, 1.3 * w0, 20001)
    dense = harmonic_balance(osc, omega=grid, voltage=b.voltage[-1]).modal_amplitude
    assert np.nanmax(dense) <= A[-1] * (1 + 1e-12) and np.nanmax(dense) > A[-1] * (1 - 1e-6)


def test_backbone_tends_to_the_free_backbone_without_damping():
    osc = SingleModeOscillator(m=1.0, d=1e-5, c=1.0, eps1=0.1, f=1.0)
    b = backbone(osc, voltages=[1e-6, 1e-5], omega_band=(0.9, 1.2))
    np.testing.assert_allclose(b.peak_omega, free_backbone(osc, b.peak_modal_amplitude), rtol=1e-9)


def _cubic_discriminant(osc, omega, voltage):
    a0, a1, a2, a3 = np.moveaxis(balance_polynomial(osc, omega=omega, voltage=voltage)[..., :4], -1, 0)
    return 18 * a3 * a2 * a1 * a0 - 4 * a2**3 * a0 + a2**2 * a1**2 - 4 * a3 * a1**3 - 27 * a3**2 * a0**2


@pytest.mark.parametrize("osc, voltage, band", [(HARD, 0.05, (0.8, 1.5)), (SOFT, 0.1, (0.8, 1.4))])
def test_jump_frequencies_equal_the_double_roots_of_the_cubic(osc, voltage, band):
    frf = frequency_response(osc, voltage=voltage, omega_band=band)
    assert len(frf.jumps) == 2
    grid = np.linspace(*band, 4001)
    disc = _cubic_discriminant(osc, grid, voltage)
    idx = np.flatnonzero(np.sign(disc[1:]) != np.sign(disc[:-1]))
    ref = [brentq(lambda w: _cubic_discriminant(osc, w, voltage), grid[i], grid[i + 1], xtol=1e-15)
           for i in idx]
    np.testing.assert_allclose([j.omega for j in frf.jumps], ref, rtol=1e-9)
    # multiplicity: at a fold the polynomial's double root is the fold amplitude
    for j in frf.jumps:
        coeffs = balance_polynomial(osc, omega=j.omega, voltage=voltage)[:4][::-1]
        X = j.from_modal_amplitude**2
        assert abs(np.polyval(np.polyder(coeffs), X)) < 1e-6 * np.abs(coeffs).max() * max(X, 1) ** 2


def test_jumps_follow_the_sweep_directions():
    up, down = frequency_response(HARD, voltage=0.05, omega_band=(0.8, 1.5)).jumps  # hardening: lower fold first
    assert (up.direction, up.sweep) == ("up", "down")
    assert (down.direction, down.sweep) == ("down", "up")
    assert down.omega > up.omega and down.from_modal_amplitude > down.to_modal_amplitude
    soft = frequency_response(SOFT, voltage=0.1, omega_band=(0.8, 1.4)).jumps
    assert [(j.direction, j.sweep) for j in soft] == [("down", "down"), ("up", "up")]


def _nayfeh_mook_jumps(osc, voltage):
    """First-order multiple scales: u'' + 2mu u' + w0^2 u + alpha u^3 = K cos(Omega t),
    a^2 [mu^2 + (sigma - 3 alpha a^2 / 8 w0)^2] = K^2 / 4 w0^2; folds where
    (sigma - 3 alpha a^2/8 w0)(sigma - 9 alpha a^2/8 w0) + mu^2 = 0 (Nayfeh & Mook, sec. 4.1)."""
    w0 = osc.natural_frequency
    mu, alpha, K = osc.d / (2 * osc.m), osc.eps1 / osc.m, osc.f * voltage / osc.m
    out = []
    for sign in (-1, 1):
        def sigma(a, sign=sign):
            return 3 * alpha * a**2 / (4 * w0) + sign * np.sqrt(9 * alpha**2 * a**4 / (64 * w0**2) - mu**2)

        def response(a):
            return a**2 * (mu**2 + (sigma(a) - 3 * alpha * a**2 / (8 * w0)) ** 2) - K**2 / (4 * w0**2)

        a_min = np.sqrt(8 * w0 * mu / (3 * abs(alpha))) * (1 + 1e-12)
        a = brentq(response, a_min, 10 * K / (w0 * mu))
        out.append(w0 + sigma(a))
    return sorted(out)


def test_weakly_nonlinear_jumps_match_nayfeh_mook():
    osc = SingleModeOscillator(m=1.0, d=0.004, c=1.0, eps1=0.004, f=1.0)
    frf = frequency_response(osc, voltage=0.01, omega_band=(0.95, 1.1))
    ours = [j.omega for j in frf.jumps]
    # first-order multiple scales and harmonic balance differ at second order in the
    # detuning sigma ~ 1e-2, i.e. by a few sigma^2
    sigma = max(ours) - 1.0
    np.testing.assert_allclose(ours, _nayfeh_mook_jumps(osc, 0.01), rtol=3 * sigma**2)


def _monodromy(osc, omega, voltage, y0):
    def rhs(t, y):
        p, v = y[0], y[1]
        u = voltage * np.cos(omega * t)
        stiff = osc.c + 3 * osc.eps1 * p * p - 2 * osc.g * p * u
        acc = ((osc.f + osc.g * p * p) * u - osc.d * v - osc.c * p - osc.eps1 * p**3) / osc.m
        phi = y[2:].reshape(2, 2)
        jac = np.array([[0.0, 1.0], [-stiff / osc.m, -osc.d / osc.m]])
        return np.concatenate([[v, acc], (jac @ phi).ravel()])

    sol = solve_ivp(rhs, (0, 2 * np.pi / omega), np.concatenate([y0, np.eye(2).ravel()]),
                    rtol=1e-11, atol=1e-13, method="DOP853")
    return sol.y[:2, -1], sol.y[2:, -1].reshape(2, 2)


def _floquet(osc, omega, voltage, amplitude, phase):
    """Shooting from the HB state to the exact periodic orbit; its Floquet multipliers."""
    y = np.array([amplitude * np.cos(phase), amplitude * omega * np.sin(phase)])
    for _ in range(30):
        end, M = _monodromy(osc, omega, voltage, y)
        step = np.linalg.solve(M - np.eye(2), end - y)
        y = y - step
        if np.linalg.norm(step) < 1e-11 * np.linalg.norm(y):
            break
    end, M = _monodromy(osc, omega, voltage, y)
    return y, np.abs(np.linalg.eigvals(M))


def test_stability_agrees_with_floquet_multipliers():
    omega, voltage = 1.1, 0.05
    r = harmonic_balance(HARD, omega=omega, voltage=voltage)
    assert r.count == 3 and list(r.stable[:3]) == [True, False, True]  # middle branch unstable
    for A, phi, stable in zip(r.modal_amplitude[:3], r.phase[:3], r.stable[:3]):
        y, multipliers = _floquet(HARD, omega, voltage, A, phi)
        assert (multipliers.max() < 1) == stable
        # the exact orbit starts within a few per cent of the single-harmonic one
        assert abs(np.hypot(y[0], y[1] / omega) - A) < 0.03 * A


def test_unstable_branch_leaves_for_a_stable_one_in_time():
    omega, voltage = 1.1, 0.05
    r = harmonic_balance(HARD, omega=omega, voltage=voltage)
    A, phi = r.modal_amplitude[1], r.phase[1]
    T = 2 * np.pi / omega
    t = np.linspace(146 * T, 150 * T, 801)
    for scale, lands_on in ((1.02, 2), (0.98, 0)):
        y0 = [scale * A * np.cos(phi), scale * A * omega * np.sin(phi)]
        sol = solve_ivp(lambda t, y: HARD.rhs(t, y, omega, voltage), (0, 150 * T), y0,
                        method="DOP853", rtol=1e-8, atol=1e-11, dense_output=True)
        fundamental = 2 * np.abs(np.mean(sol.sol(t)[0] * np.exp(-1j * omega * t)))
        assert np.argmin(np.abs(r.modal_amplitude[:3] - fundamental)) == lands_on
        assert abs(r.modal_amplitude[lands_on] - fundamental) < 0.03 * fundamental
