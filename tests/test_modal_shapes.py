"""Eigenfunctions: orthogonality, derivatives, boundary and joint conditions, sign, rigid modes.

Integrals use Gauss-Legendre quadrature on sub-intervals of each segment a quarter of the
shortest wavelength long, independently of how the library cuts the beam.
"""

import math

import numpy as np
import pytest

from piezobeam.errors import ConfigError
from piezobeam.modal import exact_modes_of_segments

# A stepped beam: five segments, stiffness and mass jumping by up to a factor 40.
X = np.array([0.0, 0.07, 0.1, 0.21, 0.3005, 0.4])
EI = np.array([11.75, 25.4, 11.75, 470.0, 3.2])
RHOA = np.array([0.585, 0.97, 0.585, 2.4, 0.3])
PAIRS = [("clamped", "free"), ("free", "free"), ("pinned", "sliding"), ("clamped", "clamped"),
         ("sliding", "free"), ("free", "pinned")]
COUNT = 30


def modes(left, right, count=COUNT):
    return exact_modes_of_segments(X, EI, RHOA, left, right, count)


def gauss_matrices(result):
    """M_ij = int rhoA Phi_i Phi_j, K_ij = int EI Phi_i'' Phi_j'' (segment-wise quadrature)."""
    g, w = np.polynomial.legendre.leggauss(20)
    lam = (RHOA * result.omega.max() ** 2 / EI) ** 0.25
    M = K = 0.0
    for i in range(EI.size):
        cells = max(1, int(math.ceil((X[i + 1] - X[i]) * lam[i] / (math.pi / 2))))
        edges = np.linspace(X[i], X[i + 1], cells + 1)
        half = 0.5 * np.diff(edges)
        x = ((edges[:-1] + half)[:, None] + half[:, None] * g).ravel()
        weight = (half[:, None] * w).ravel()
        phi, phi2 = result.shapes(x), result.shapes(x, 2)
        M = M + RHOA[i] * (phi * weight) @ phi.T
        K = K + EI[i] * (phi2 * weight) @ phi2.T
    return M, K


@pytest.mark.parametrize("pair", PAIRS)
def test_mass_and_stiffness_orthogonality(pair):
    result = modes(*pair)
    M, K = gauss_matrices(result)
    np.testing.assert_allclose(M, np.eye(COUNT), atol=1e-10)
    scale = np.maximum(result.omega, result.omega[result.n_rigid])
    np.testing.assert_allclose(K / np.outer(scale, scale), np.diag((result.omega / scale) ** 2), atol=1e-10)


@pytest.mark.parametrize("pair", PAIRS[:3])
def test_derivatives_match_finite_differences(pair):
    result = modes(*pair, 12)
    x = np.linspace(0.01, 0.39, 40)
    x = x[np.min(np.abs(x[:, None] - X[None, :]), axis=1) > 2e-3]  # away from joints
    h = 1e-5
    for d in range(1, 4):
        fd = (result.shapes(x + h, d - 1) - result.shapes(x - h, d - 1)) / (2 * h)
        exact = result.shapes(x, d)
        scale = np.abs(exact).max(axis=1, keepdims=True)
        scale[scale == 0] = 1.0  # rigid-body modes
        np.testing.assert_allclose(fd / scale, exact / scale, atol=2e-6)


FIXED = {"clamped": (0, 1), "free": (2, 3), "pinned": (0, 2), "sliding": (1, 3)}


def _scaled(result, x, d):
    """d-th derivative divided by lambda^d max|Phi| (lambda of the segment at x)."""
    seg = np.clip(np.searchsorted(X, x, side="right") - 1, 0, EI.size - 1)
    lam = (RHOA[seg] * np.maximum(result.omega, 1.0) ** 2 / EI[seg]) ** 0.25
    peak = np.abs(result.shapes(np.linspace(0, 0.4, 801))).max(axis=1)
    return result.shapes([x], d)[:, 0] / (lam**d * peak)


@pytest.mark.parametrize("pair", PAIRS)
def test_boundary_conditions(pair):
    result = modes(*pair)
    for end, bc in ((0.0, pair[0]), (0.4, pair[1])):
        for d in FIXED[bc]:
            np.testing.assert_allclose(_scaled(result, end, d), 0.0, atol=1e-9)


@pytest.mark.parametrize("pair", PAIRS[:3])
def test_joint_conditions(pair):
    """w, w', moment EI w'' and shear EI w''' continuous at every joint."""
    result = modes(*pair)
    for i, xj in enumerate(X[1:-1], start=1):
        left, right = xj * (1 - 1e-13), xj
        for d, factors in ((0, (1, 1)), (1, (1, 1)), (2, (EI[i - 1], EI[i])), (3, (EI[i - 1], EI[i]))):
            a = factors[0] * result.shapes([left], d)[:, 0]
            b = factors[1] * result.shapes([right], d)[:, 0]
            scale = np.abs(factors[1] * result.shapes(np.linspace(0, 0.4, 401), d)).max(axis=1)
            scale[scale == 0] = 1.0
            np.testing.assert_allclose(a / scale, b / scale, atol=1e-8)


def test_sign_rule_and_scalar_points():
    cf = modes("clamped", "free", 10)
    assert np.all(cf.shapes(0.4)[:, 0] > 0)  # positive tip deflection
    assert cf.shapes(0.2).shape == (10, 1)
    cc = modes("clamped", "clamped", 10)
    assert np.all(cc.shapes(0.4, 2)[:, 0] > 0)  # positive moment at the right clamp
    ps = modes("pinned", "sliding", 10)
    assert np.all(ps.shapes(0.4)[:, 0] > 0)
    again = modes("clamped", "free", 10)
    np.testing.assert_array_equal(cf.shapes(X), again.shapes(X))


def test_rigid_modes_free_free():
    result = modes("free", "free", 4)
    assert result.n_rigid == 2
    np.testing.assert_array_equal(result.omega[:2], 0.0)
    mass = np.sum(RHOA * np.diff(X))
    x = np.linspace(0, 0.4, 9)
    np.testing.assert_allclose(result.shapes(x)[0], 1 / math.sqrt(mass), rtol=1e-12)
    np.testing.assert_allclose(result.shapes(x, 2)[:2], 0.0, atol=1e-12)
    slope = result.shapes(x, 1)[1]
    np.testing.assert_allclose(slope, slope[0], rtol=1e-12)
    assert slope[0] > 0 and result.shapes(0.4)[1, 0] > 0
    centre = np.sum(RHOA * np.diff(X) * 0.5 * (X[1:] + X[:-1])) / mass
    np.testing.assert_allclose(result.shapes([centre])[1], 0.0, atol=1e-12)


@pytest.mark.parametrize("pair, rigid", [(("pinned", "free"), 1), (("sliding", "sliding"), 1),
                                         (("free", "sliding"), 1), (("clamped", "free"), 0)])
def test_rigid_mode_count(pair, rigid):
    result = modes(*pair, 3)
    assert result.n_rigid == rigid
    assert np.all(result.omega[rigid:] > 0)
    if pair == ("pinned", "free"):
        np.testing.assert_allclose(result.shapes(0.0)[0], 0.0, atol=1e-14)  # rotation about the pin


def test_fewer_modes_than_rigid_modes():
    result = modes("free", "free", 1)
    assert result.count == 1 and result.omega.tolist() == [0.0]
    assert result.shapes(X).shape == (1, X.size)


def test_bad_derivative_order():
    with pytest.raises(ConfigError, match="derivative"):
        modes("clamped", "free", 2).shapes(0.1, 4)


def test_plot_returns_axes_with_patches(tmp_path):
    result = exact_modes_of_segments(X, EI, RHOA, "clamped", "free", 3, patch_regions=[(0.07, 0.1)])
    ax = result.plot()
    assert len(ax.lines) >= 3 and len(ax.patches) == 1
    path = tmp_path / "modes.png"
    ax.figure.savefig(path)
    assert path.stat().st_size > 1000
