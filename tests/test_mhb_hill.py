"""Hill's method: exponents of linear systems in closed form, and the partial (Arnoldi) spectrum."""

import numpy as np
import pytest

from piezobeam.mhb import Balance, PolynomialModel
from piezobeam.mhb.hill import floquet_exponents, multipliers

M = np.diag([1.0, 2.0, 1.5])
K = np.array([[3.0, -1.0, 0.0], [-1.0, 2.0, -0.5], [0.0, -0.5, 1.0]])
D = 0.02 * M + 0.01 * K


def state_matrix_eigenvalues():
    n = M.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    return np.linalg.eigvals(a)


@pytest.mark.parametrize("omega", [0.3, 0.9, 2.5])
@pytest.mark.parametrize("harmonics", [1, 4])
def test_linear_exponents_are_the_state_matrix_eigenvalues(omega, harmonics):
    # for a linear system every Floquet exponent class contains an eigenvalue of the state matrix;
    # the multipliers exp(lambda T) therefore agree whatever representative is chosen
    model = PolynomialModel(M, D, K)
    b = Balance(model, harmonics)
    x = np.zeros(b.size)
    lam = floquet_exponents(b, b.jacobian(x, omega=omega, voltage=0.0), omega=omega)
    expected = multipliers(state_matrix_eigenvalues(), omega=omega)
    got = multipliers(lam, omega=omega)
    assert np.allclose(np.sort(np.abs(got)), np.sort(np.abs(expected)), rtol=1e-10)
    for mu in expected:
        assert np.min(np.abs(got - mu)) < 1e-10


def test_partial_spectrum_keeps_the_least_damped_exponents():
    terms = [(0, 0.3, [3, 0, 0]), (1, 0.2, [1, 2, 0]), (2, -0.1, [0, 1, 2])]
    model = PolynomialModel(M, D, K, terms, [(0, 0.2, [0, 0, 0])])
    b = Balance(model, 5)
    rng = np.random.default_rng(4)
    x = 0.3 * rng.normal(size=b.size)
    jac = b.jacobian(x, omega=1.1, voltage=1.0)
    full = floquet_exponents(b, jac, omega=1.1)
    part = floquet_exponents(b, jac, omega=1.1, dense_limit=0, nearest=24)
    found = part[np.isfinite(part)]
    assert found.size >= 2
    assert found.real.max() == pytest.approx(full.real.max(), rel=1e-8)
    for lam in found:
        assert np.min(np.abs(multipliers(full, omega=1.1) - multipliers(lam, omega=1.1))) < 1e-8


def two_mode_monodromy(omega, state, k2=40.0):
    """q0'' + 0.05 q0' + q0 + 0.1 q0^3 + 0.5 q0 q1^2 = 0.18 cos, q1'' + 0.1 q1' + k2 q1 + 0.5 q0^2 q1 = 0."""
    from scipy.integrate import solve_ivp

    d0, d1 = 0.05, 0.1

    def rhs(t, y):
        q0, q1, v0, v1 = y[:4]
        a0 = 0.18 * np.cos(omega * t) - d0 * v0 - q0 - 0.1 * q0**3 - 0.5 * q0 * q1**2
        a1 = -d1 * v1 - k2 * q1 - 0.5 * q0**2 * q1
        jac = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                        [-1 - 0.3 * q0**2 - 0.5 * q1**2, -q0 * q1, -d0, 0],
                        [-q0 * q1, -k2 - 0.5 * q0**2, 0, -d1]])
        return np.concatenate([[v0, v1, a0, a1], (jac @ y[4:].reshape(4, 4)).ravel()])
    sol = solve_ivp(rhs, (0, 2 * np.pi / omega), np.concatenate([state, np.eye(4).ravel()]),
                    method="DOP853", rtol=1e-12, atol=1e-14)
    return sol.y[4:, -1].reshape(4, 4)


def test_far_modes_keep_their_own_exponents_on_an_unstable_branch():
    # the second mode is 6.3 times the excitation frequency: its centred exponent must win
    # over shifted copies of the first mode's (which would fake a Neimark-Sacker pair)
    from piezobeam.mhb import frequency_response
    k2 = 40.0
    model = PolynomialModel(np.eye(2), np.diag([0.05, 0.1]), np.diag([1.0, k2]),
                            [(0, 0.1, [3, 0]), (0, 0.5, [1, 2]), (1, 0.5, [2, 1])], [(0, 0.18, [0, 0])])
    path = frequency_response(model, voltage=1.0, band_hz=(0.5 / (2 * np.pi), 1.6 / (2 * np.pi)), harmonics=3)
    assert [b.kind for b in path.bifurcations] == ["fold", "fold"]
    unstable = np.flatnonzero(~path.stable)
    i = unstable[unstable.size // 2]
    omega = 2 * np.pi * path.frequency_hz[i]
    c, k = path.coefficients[i], np.arange(1, 4)
    state = np.concatenate([c[0] + c[1::2].sum(0), omega * (k[:, None] * c[2::2]).sum(0)])
    mu = np.linalg.eigvals(two_mode_monodromy(omega, state, k2))
    for m in mu:
        assert np.min(np.abs(path.multipliers[i] - m)) < 3e-3 * abs(m)   # H = 3: truncation ~1e-3
