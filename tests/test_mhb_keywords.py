"""The engine's public pieces take the frequency by keyword, with the unit in the name.

A positional number after the model (or the balance and its state) is refused with one
PiezobeamError that names ``omega=``; the same call by keyword gives the result the balance's
own definition predicts (checked here on the linear oscillator, where it is closed form).
"""

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.mhb import (
    Balance,
    PolynomialModel,
    frequency_response,
    monodromy,
    orbit_start,
    periodic_orbit,
    refine_state,
    simulate,
    voltage_response,
)
from piezobeam.mhb.hill import floquet_exponents, hill_spectrum, multipliers

NAMES_KEYWORD = r"omega= \(rad/s\)"

# q'' + 0.1 q' + q + 0.2 q^3 = u: Duffing with a unit load
DUFFING = PolynomialModel([[1.0]], [[0.1]], [[1.0]], [(0, 0.2, [3])], excitation=[(0, 1.0, [0])])
H = 3


@pytest.fixture(scope="module")
def balance():
    return Balance(DUFFING, H)


@pytest.fixture(scope="module")
def state(balance):
    return 0.01 * np.arange(1, balance.size + 1)


BALANCE_CALLS = {
    "residual": lambda b, x: b.residual(x, 1.1, 0.5),
    "jacobian": lambda b, x: b.jacobian(x, 1.1, 0.5),
    "evaluate": lambda b, x: b.evaluate(x, 1.1, 0.5),
    "force": lambda b, x: b.force(x, 1.1, 0.5),
    "force_jacobians": lambda b, x: b.force_jacobians(x, 1.1, 0.5),
    "rate_samples": lambda b, x: b.rate_samples(x, 1.1),
    "d_omega": lambda b, x: b.d_omega(x, 1.1),
    "d_voltage": lambda b, x: b.d_voltage(x, 1.1, 0.5),
    "linear_operator": lambda b, x: b.linear_operator(1.1),
    "linear_solution": lambda b, x: b.linear_solution(1.1, 0.5),
}


@pytest.mark.parametrize("name", sorted(BALANCE_CALLS))
def test_balance_methods_refuse_a_positional_frequency(balance, state, name):
    with pytest.raises(PiezobeamError, match=rf"Balance\.{name}: pass the frequency as {NAMES_KEYWORD}"):
        BALANCE_CALLS[name](balance, state)


def test_hill_helpers_refuse_a_positional_frequency(balance, state):
    jac = balance.jacobian(state, omega=1.1, voltage=0.5)
    for call in (lambda: floquet_exponents(balance, jac, 1.1), lambda: hill_spectrum(balance, jac, 1.1),
                 lambda: multipliers(np.zeros(2), 1.1)):
        with pytest.raises(PiezobeamError, match=NAMES_KEYWORD):
            call()


def test_engine_functions_refuse_a_positional_frequency(balance, state):
    # each error names the frequency keyword that function takes, with its unit
    calls = ((lambda: frequency_response(DUFFING, 0.5, (0.15, 0.2)), r"band_hz= \(Hz\)"),
             (lambda: voltage_response(DUFFING, 0.17, 1.0), r"frequency_hz= \(Hz\)"),
             (lambda: refine_state(balance, state, 1.1, 0.5), NAMES_KEYWORD),
             (lambda: orbit_start(np.zeros((2 * H + 1, 1)), 1.1), NAMES_KEYWORD),
             (lambda: simulate(DUFFING, 0.17, 0.5, 3), r"frequency_hz= \(Hz\)"),
             (lambda: monodromy(DUFFING, 0.17, 0.5, np.zeros(2)), r"frequency_hz= \(Hz\)"),
             (lambda: periodic_orbit(DUFFING, 0.17, 0.5, np.zeros(2)), r"frequency_hz= \(Hz\)"))
    for call, keyword in calls:
        with pytest.raises(PiezobeamError, match=keyword):
            call()


def test_the_error_counts_the_arguments_that_may_stay_positional(balance, state):
    with pytest.raises(PiezobeamError, match=r"after x is keyword-only \(got 3 positional arguments where 1 is"):
        balance.residual(state, 1.1, 0.5)
    jac = balance.jacobian(state, omega=1.1, voltage=0.5)
    with pytest.raises(PiezobeamError, match=r"after balance, jacobian is keyword-only \(got 3 .* where 2 are"):
        floquet_exponents(balance, jac, 1.1)


def test_keyword_calls_give_the_linear_closed_form():
    # without the cubic term the balance is linear: the harmonic-1 amplitude is U / |k - Omega^2 m + i Omega d|
    linear = PolynomialModel([[1.0]], [[0.1]], [[1.0]], [], excitation=[(0, 1.0, [0])])
    b, omega, voltage = Balance(linear, H), 1.1, 0.5
    x = b.linear_solution(omega=omega, voltage=voltage)
    c = b.coefficients(x)[:, 0]
    expected = voltage / abs(1.0 - omega**2 + 1j * 0.1 * omega)
    assert np.hypot(c[1], c[2]) == pytest.approx(expected, rel=1e-12)
    assert np.abs(b.residual(x, omega=omega, voltage=voltage)).max() < 1e-14
    # the exponents of q'' + 0.1 q' + q = 0: -0.05 +- i sqrt(1 - 0.05^2), whatever the forcing
    lam = floquet_exponents(b, b.jacobian(x, omega=omega, voltage=voltage), omega=omega)
    np.testing.assert_allclose(np.sort(lam.imag), [-np.sqrt(1 - 0.05**2), np.sqrt(1 - 0.05**2)], atol=1e-10)
    np.testing.assert_allclose(lam.real, -0.05, atol=1e-12)
    np.testing.assert_allclose(np.abs(multipliers(lam, omega=omega)), np.exp(-0.05 * 2 * np.pi / omega), rtol=1e-12)
