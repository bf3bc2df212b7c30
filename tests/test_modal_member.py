"""The closed-form member: dynamic stiffness against the textbook hyperbolic formulas."""

import numpy as np
import pytest

from piezobeam.modal.member import NU_SWITCH, krylov, member_matrix, member_stiffness


def textbook(nu):
    """k11, k12, k13, k14, k22, k24 with cosh/sinh (fine for moderate nu)."""
    c, s, C, S = np.cos(nu), np.sin(nu), np.cosh(nu), np.sinh(nu)
    d = 1 - c * C
    return np.array([nu**3 * (c * S + s * C), nu**2 * s * S, -nu**3 * (s + S), nu**2 * (C - c),
                     nu * (s * C - c * S), nu * (S - s)]) / d


@pytest.mark.parametrize("nu", [0.9, 1.2, 2.0, 3.3, 6.0, 9.7, 14.0])
def test_against_hyperbolic_formulas(nu):
    np.testing.assert_allclose(member_stiffness(np.array([nu]))[:, 0], textbook(nu), rtol=1e-11)


def test_static_limit_and_no_overflow():
    np.testing.assert_allclose(member_stiffness(np.array([0.0, 1e-6]))[:, 0], [12, 6, -12, 6, 4, 2])
    np.testing.assert_allclose(member_stiffness(np.array([1e-6]))[:, 0], [12, 6, -12, 6, 4, 2], rtol=1e-12)


@pytest.mark.parametrize("nu", [50.0, 800.0])
def test_long_members_without_overflow(nu):
    """cosh(800) overflows in double precision; the scaled form needs no more than it."""
    import mpmath as mp

    mp.mp.dps = 40
    x = mp.mpf(nu)
    c, s, C, S = mp.cos(x), mp.sin(x), mp.cosh(x), mp.sinh(x)
    d = 1 - c * C
    ref = [x**3 * (c * S + s * C) / d, x**2 * s * S / d, -x**3 * (s + S) / d, x**2 * (C - c) / d,
           x * (s * C - c * S) / d, x * (S - s) / d]
    np.testing.assert_allclose(member_stiffness(np.array([nu]))[:, 0], [float(v) for v in ref], rtol=1e-12)


def test_both_bases_agree_at_the_switch():
    nu = np.array([NU_SWITCH * (1 - 1e-12), NU_SWITCH])
    k = member_stiffness(nu)
    np.testing.assert_allclose(k[:, 0], k[:, 1], rtol=1e-11)


def test_matrix_symmetric_and_krylov_limit():
    k = member_matrix(np.array([2.5]))[0]
    np.testing.assert_allclose(k, k.T)
    g = krylov(np.array([0.0, 1e-3]), np.array([0.5, 1.0]))
    np.testing.assert_allclose(g[0], [1, 0.5, 0.125, 0.5**3 / 6])
    np.testing.assert_allclose(g[1], [1, 1, 0.5, 1 / 6], rtol=1e-12)
