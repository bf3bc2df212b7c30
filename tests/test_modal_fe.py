"""A stepped beam against a cubic Hermite finite-element model written here.

Hermite elements with the consistent mass matrix give upper bounds of omega^2 with error
O(h^4); the exact values must reproduce that order when used as the limit, and
Richardson extrapolation of two meshes must land far closer to them than either mesh.
"""

import numpy as np
import pytest
import scipy.linalg as la

from piezobeam.modal import exact_modes_of_segments

X = np.array([0.0, 0.07, 0.1, 0.21, 0.3005, 0.4])
EI = np.array([11.75, 25.4, 11.75, 470.0, 3.2])
RHOA = np.array([0.585, 0.97, 0.585, 2.4, 0.3])
FIXED = {"clamped": (0, 1), "free": (), "pinned": (0,), "sliding": (1,)}
MODES = 6


def hermite_eigenvalues(x, EI, rhoA, left, right, per_segment, count):
    """omega^2 of the FE model with per_segment[i] equal elements on segment i."""
    nodes = np.concatenate([np.linspace(a, b, n + 1)[:-1] for a, b, n in zip(x[:-1], x[1:], per_segment)]
                           + [x[-1:]])
    props = np.repeat(np.arange(len(EI)), per_segment)
    ndof = 2 * nodes.size
    K, M = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    for e, s in enumerate(props):
        h = nodes[e + 1] - nodes[e]
        k = EI[s] / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                     [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        m = rhoA[s] * h / 420 * np.array([[156, 22 * h, 54, -13 * h],
                                          [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                          [54, 13 * h, 156, -22 * h],
                                          [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
        K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += k
        M[2 * e:2 * e + 4, 2 * e:2 * e + 4] += m
    drop = list(FIXED[left]) + [ndof - 2 + d for d in FIXED[right]]
    keep = np.setdiff1d(np.arange(ndof), drop)
    return la.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True,
                   subset_by_index=[0, count - 1])


def _errors(pair, h, modes):
    exact = exact_modes_of_segments(X, EI, RHOA, *pair, MODES).omega[modes] ** 2
    base = np.ceil(np.diff(X) / h).astype(int)
    coarse = hermite_eigenvalues(X, EI, RHOA, *pair, base, MODES)[modes]
    fine = hermite_eigenvalues(X, EI, RHOA, *pair, 2 * base, MODES)[modes]
    return exact, coarse, fine


PAIRS = [("clamped", "free"), ("pinned", "sliding"), ("clamped", "clamped")]


@pytest.mark.parametrize("pair", PAIRS)
def test_fourth_order_convergence_to_the_exact_values(pair):
    """Modes 2-6 on elements of about 30 mm and 15 mm."""
    exact, coarse, fine = _errors(pair, 0.03, slice(1, MODES))
    e_coarse, e_fine = coarse - exact, fine - exact
    assert np.all(e_fine > 0) and np.all(e_coarse > e_fine)  # Rayleigh-Ritz upper bounds
    np.testing.assert_allclose(np.log2(e_coarse / e_fine), 4.0, atol=0.2)
    richardson = (16 * fine - coarse) / 15
    assert np.all(np.abs(richardson - exact) < 0.15 * e_fine)


@pytest.mark.parametrize("pair", PAIRS)
def test_first_mode_on_coarse_meshes(pair):
    """The first mode's error on finer meshes (< 1e-7) is below the FE eigensolver's rounding."""
    exact, coarse, fine = _errors(pair, 0.1, slice(0, 1))
    e_coarse, e_fine = coarse - exact, fine - exact
    assert e_fine[0] > 0 and e_fine[0] / exact[0] < 1e-5
    np.testing.assert_allclose(np.log2(e_coarse / e_fine), 4.0, atol=0.25)
    assert abs((16 * fine[0] - coarse[0]) / 15 - exact[0]) < 0.15 * e_fine[0]
