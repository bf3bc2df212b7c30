"""The element forces are derivatives of the discretised enthalpy, the tangent of the forces."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.fem import FEModel
from piezobeam.system import Patch, default_system


def asymmetric_system():
    """One patch on the top face only: E1, gamma1 (quadratic terms) no longer cancel."""
    s = default_system()
    return replace(s, patches=(replace(s.patches[0], faces="top"),
                               Patch(0.3, 0.05, 0.0005, "PIC151", faces="bottom")))


@pytest.fixture(params=["paper", "consistent", "asymmetric"])
def model(request):
    s = asymmetric_system() if request.param == "asymmetric" else default_system().with_convention(request.param)
    return FEModel.from_system(s, elements=17)


def state(model, seed=0):
    rng = np.random.default_rng(seed)
    # curvatures of a few 1e-2 1/m, large enough for every term of the law to matter
    x = model.mesh.nodes
    w = 0.01 * np.sin(np.pi * x / 0.4) + 0.002 * rng.normal(size=x.size) * x
    full = np.zeros(model.mesh.n_dofs)
    full[0::2], full[1::2] = w, np.gradient(w, x)
    return full[model.mesh.free_dofs]


def central(fun, q, h):
    return np.array([(fun(q + h * e) - fun(q - h * e)) / (2 * h) for e in np.eye(len(q))])


@pytest.mark.parametrize("U", [0.0, 80.0])
def test_internal_force_is_the_gradient_of_the_enthalpy(model, U):
    q = state(model)
    f = model.internal_force(q, U)
    fd = central(lambda p: model.enthalpy(p, U), q, 1e-7 * np.abs(q).max())
    np.testing.assert_allclose(fd, f, rtol=0, atol=1e-6 * np.abs(f).max())


@pytest.mark.parametrize("U", [0.0, 80.0])
def test_tangent_is_the_jacobian_of_the_internal_force_and_symmetric(model, U):
    q = state(model, 1)
    K = model.tangent(q, U).toarray()
    fd = central(lambda p: model.internal_force(p, U), q, 1e-7 * np.abs(q).max()).T
    np.testing.assert_allclose(fd, K, rtol=0, atol=1e-6 * np.abs(K).max())
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-13 * np.abs(K).max())


def test_linearisation_at_rest_gives_the_stiffness_and_the_load(model):
    zero = np.zeros(model.n)
    K = model.stiffness.toarray()
    np.testing.assert_allclose(model.tangent(zero, 0.0).toarray(), K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    fd = -(model.internal_force(zero, 1e-3) - model.internal_force(zero, -1e-3)) / 2e-3
    np.testing.assert_allclose(fd, model.load, atol=1e-12 * np.abs(model.load).max())


def test_band_dense_and_batched_forms_agree(model):
    q = np.stack([state(model, 2), state(model, 3)])
    U = np.array([30.0, -50.0])
    f = model.internal_force(q, U)
    dense = model.tangent_dense(q, U)
    for i in range(2):
        np.testing.assert_allclose(f[i], model.internal_force(q[i], U[i]), rtol=0, atol=1e-13 * np.abs(f).max())
        K = model.tangent(q[i], U[i]).toarray()
        np.testing.assert_allclose(dense[i], K, rtol=1e-13, atol=1e-9)
        band = model.tangent_band(q[i], U[i])
        rows, cols = np.nonzero(K)
        np.testing.assert_allclose(band[6 + rows - cols, cols], K[rows, cols])


def test_enthalpy_quadrature_is_exact_for_the_quartic_law():
    """One element under uniform curvature: Pi = h H_L(kappa, U) exactly."""
    s = default_system()
    model = FEModel.from_system(s, elements=3)
    seg = model.mesh.segments[1]
    kappa, U = 0.03, 40.0
    x = model.mesh.nodes
    w = 0.5 * kappa * x**2
    full = np.zeros(model.mesh.n_dofs)
    full[0::2], full[1::2] = w, kappa * x
    total = model.enthalpy(full[model.mesh.free_dofs], U)
    expected = sum(sg.length * sg.section.enthalpy(kappa, U) for sg in model.mesh.segments)
    assert total == pytest.approx(expected, rel=1e-13)
    assert seg.section.moment_law.shape == (4, 3)
