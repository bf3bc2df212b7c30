"""The parametric term g p^2 U (g != 0): harmonic balance against direct time integration."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.hb import SingleModeOscillator, amplitude_vs_voltage, harmonic_balance, voltage_curve

VOLTAGE = 0.05


def _oscillator(g):
    return SingleModeOscillator(m=1.0, d=0.05, c=1.0, eps1=0.05, f=1.0, g=g)


def _integrated_fundamental(osc, omega, voltage, y0, periods=100, window=5):
    """Amplitude of the Omega-harmonic of the settled time response, and of the third."""
    T = 2 * np.pi / omega
    sol = solve_ivp(lambda t, y: osc.rhs(t, y, omega, voltage), (0, periods * T), y0,
                    method="DOP853", rtol=1e-9, atol=1e-12, dense_output=True)
    t = np.linspace((periods - window) * T, periods * T, 400 * window, endpoint=False)
    p = sol.sol(t)[0]
    return 2 * abs(np.mean(p * np.exp(-1j * omega * t))), 2 * abs(np.mean(p * np.exp(-3j * omega * t)))


@pytest.mark.parametrize("g", [0.5, -0.5])
@pytest.mark.parametrize("omega", [0.95, 1.0, 1.05])
def test_parametric_case_matches_time_integration(g, omega):
    osc = _oscillator(g)
    r = harmonic_balance(osc, omega=omega, voltage=VOLTAGE)
    assert r.count == 1 and r.stable[0]
    A, phi = r.modal_amplitude[0], r.phase[0]
    without = harmonic_balance(_oscillator(0.0), omega=omega, voltage=VOLTAGE).modal_amplitude[0]
    assert abs(A - without) > 0.05 * without  # the parametric term matters here
    assert (A > without) == (g * osc.f > 0)
    # start 10 % off the predicted state so that the integration has to find it
    y0 = [0.9 * A * np.cos(phi), 0.9 * A * omega * np.sin(phi)]
    fundamental, third = _integrated_fundamental(osc, omega, VOLTAGE, y0)
    assert third < 0.01 * fundamental  # one harmonic dominates
    assert abs(fundamental - A) < 0.01 * A


def test_voltage_curve_inverts_the_solver():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0, g=0.3)
    r = amplitude_vs_voltage(osc, omega=0.97, voltages=np.linspace(0.0, 0.03, 31))
    finite = np.isfinite(r.states.modal_amplitude)
    U, _ = voltage_curve(osc, omega=0.97, amplitudes=r.states.modal_amplitude[finite])
    expected = np.broadcast_to(r.voltage[:, None], r.states.modal_amplitude.shape)[finite]
    np.testing.assert_allclose(U, expected, rtol=1e-9, atol=1e-15)
    assert r.states.count.max() == 3  # the S-shaped amplitude-voltage curve
