"""The finite elements' balance and the engine's bifurcation tests take the frequency by keyword.

A positional frequency (or voltage) is refused with one PiezobeamError that names ``omega=``;
the keyword calls give what an independent route predicts: on a linear material law the FE
balance is solved by the direct linear response, and the unstable-multiplier counts are
those of exponents placed by hand.
"""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel
from piezobeam.fem.balance import Balance
from piezobeam.fem.linear import harmonic_response
from piezobeam.mhb.bifurcation import point_tests, unstable_counts
from piezobeam.system import default_system

NAMES_KEYWORD = r"omega= \(rad/s\)"
OMEGA, H, SAMPLES = 2 * np.pi * 15.0, 3, 32


def _linear_model():
    system = default_system()
    mat = next(m for m in system.materials if m.is_piezoelectric)
    linear = replace(mat, youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0)
    return FEModel.from_system(system.with_materials(linear), elements=16)


@pytest.fixture(scope="module")
def model():
    return _linear_model()


@pytest.fixture(scope="module")
def balance(model):
    return Balance(model, omega=OMEGA, harmonics=H, samples=SAMPLES)


def test_fem_balance_refuses_a_positional_frequency(model, balance):
    with pytest.raises(PiezobeamError, match=rf"Balance\.__init__: pass the frequency as {NAMES_KEYWORD}; "
                                             r"every argument after model is keyword-only"):
        Balance(model, OMEGA, H, SAMPLES)
    X = np.zeros((2 * H + 1, model.n))
    calls = {"residual": lambda: balance.residual(X, 10.0), "jacobian_band": lambda: balance.jacobian_band(X, 10.0),
             "newton_step": lambda: balance.newton_step(X, 10.0), "newton": lambda: balance.newton(X, 10.0, 1e-10, 5)}
    for name, call in calls.items():
        with pytest.raises(PiezobeamError, match=rf"Balance\.{name}: .*every argument after X is keyword-only"):
            call()


def test_fem_balance_by_keyword_is_solved_by_the_linear_response(model, balance):
    """Linear material: the AFT balance of the direct solution of (K - Omega^2 M + i Omega D) Q
    = load U vanishes to round-off, and Newton from zero lands on it in one step."""
    U = 10.0
    Q = harmonic_response(model, omega=OMEGA, voltage=U)
    X = np.zeros((2 * H + 1, model.n))
    X[1], X[2] = Q.real, -Q.imag
    scale = np.abs(balance.residual(np.zeros_like(X), voltage=U)).max()
    assert np.abs(balance.residual(X, voltage=U)).max() <= 1e-9 * scale
    X_newton, converged, iterations = balance.newton(np.zeros_like(X), voltage=U, tol=1e-10, max_iterations=5)
    assert converged and iterations <= 2
    np.testing.assert_allclose(X_newton, X, atol=1e-9 * np.abs(X).max())
    np.testing.assert_allclose(balance.frequencies, OMEGA * np.arange(1, H + 1), rtol=1e-15)


def test_bifurcation_helpers_refuse_a_positional_frequency():
    with pytest.raises(PiezobeamError, match=rf"unstable_counts: pass the frequency as {NAMES_KEYWORD}"):
        unstable_counts(np.zeros(2), OMEGA)
    with pytest.raises(PiezobeamError, match=rf"point_tests: pass the frequency as {NAMES_KEYWORD}; every argument "
                                             r"after Gy, t_y, exponents is keyword-only"):
        point_tests(np.eye(1, 2), np.array([0.0, 1.0]), None, OMEGA)


def test_unstable_counts_by_keyword_match_exponents_placed_by_hand():
    """Multiplier exp(2 pi lambda / Omega): a growing exponent with imaginary part 0, Omega / 2
    or 0.3 Omega is a real positive, real negative or complex multiplier outside the circle."""
    growing = 0.05 * OMEGA
    exps = np.array([growing, growing + 0.5j * OMEGA, growing - 0.5j * OMEGA, growing + 0.3j * OMEGA,
                     growing - 0.3j * OMEGA, -growing + 0.3j * OMEGA, -growing])
    assert unstable_counts(exps, omega=OMEGA) == (1, 2, 2)
    Gy = np.array([[1.0, 2.0]])
    t_y = np.array([0.6, -0.8])
    tests = point_tests(Gy, t_y, exps, omega=OMEGA)
    assert tests.counts == (1, 2, 2) and tests.slope == -0.8
    # det [[1, 2], [0.6, -0.8]] = -2
    assert tests.det < 0
