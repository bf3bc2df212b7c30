"""The AFT balance: exact projection, exact Jacobian, dense = sparse, and H = 1 = eq. (31)."""

import math

import numpy as np
import pytest
import scipy.sparse as sp

from piezobeam import hb
from piezobeam.mhb import Balance, PolynomialModel, frequency_response, oscillator_model, voltage_response
from piezobeam.mhb.fourier import sample_count
from piezobeam.system import default_system

TWO_DOF = dict(mass=[[1.0, 0.1], [0.1, 2.0]], damping=[[0.1, 0], [0, 0.2]], stiffness=[[2.0, -1.0], [-1.0, 3.0]],
               terms=[(0, 0.5, [1, 2]), (1, 2.0, [3, 0]), (1, -0.7, [0, 2])],
               excitation=[(0, 1.0, [0, 0]), (1, 0.3, [1, 1])])


class SparseCopy:
    """The same model with scipy.sparse matrices."""

    def __init__(self, model):
        self._m = model
        self.n, self.degree, self.output, self.pattern = model.n, model.degree, model.output, model.pattern
        self.mass, self.damping, self.stiffness = (sp.csr_matrix(a) for a in
                                                   (model.mass, model.damping, model.stiffness))

    def force(self, q, u):
        return self._m.force(q, u)

    def force_jacobian(self, q, u):
        return self._m.force_jacobian(q, u)


def test_sample_count_is_exact_for_the_degree():
    assert sample_count(7, 3) >= 4 * 7 + 1
    duffing = PolynomialModel([[1.0]], [[0.0]], [[1.0]], [(0, 1.0, [3])])
    a, H = 0.8, 3
    x = np.zeros(2 * H + 1)
    x[5] = a                                   # q = a cos(3 tau)
    r = Balance(duffing, H).residual(x, omega=1.0, voltage=0.0)
    # q'' + q + q^3 = -8 a cos 3tau + a^3 (3/4 cos 3tau + 1/4 cos 9tau); harmonic 9 is not balanced
    expected = np.zeros(2 * H + 1)
    expected[5] = -8 * a + 0.75 * a**3
    assert np.allclose(r, expected, rtol=0, atol=1e-15)
    aliased = Balance(duffing, H, samples=2 * H + 1).residual(x, omega=1.0, voltage=0.0)
    assert not np.allclose(aliased, expected, atol=1e-3)


@pytest.fixture
def sparse_always(monkeypatch):
    """Sparse models assembled sparse at any size (by default small ones are assembled dense)."""
    from piezobeam.mhb import balance
    monkeypatch.setattr(balance, "DENSE_SIZE", 0)


@pytest.mark.parametrize("sparse", [False, True])
def test_jacobians_match_central_differences(sparse, sparse_always):
    model = PolynomialModel(**TWO_DOF)
    b = Balance(SparseCopy(model) if sparse else model, 3)
    rng = np.random.default_rng(3)
    x, omega, u = 0.3 * rng.normal(size=b.size), 1.3, 0.7
    jac = b.jacobian(x, omega=omega, voltage=u)
    assert sp.issparse(jac) == sparse
    jac = jac.toarray() if sparse else jac
    h = 1e-6
    fd = np.column_stack([(b.residual(x + h * e, omega=omega, voltage=u)
                           - b.residual(x - h * e, omega=omega, voltage=u)) / (2 * h) for e in np.eye(b.size)])
    assert np.allclose(jac, fd, rtol=1e-7, atol=1e-8)
    d_om = (b.residual(x, omega=omega + h, voltage=u) - b.residual(x, omega=omega - h, voltage=u)) / (2 * h)
    d_u = (b.residual(x, omega=omega, voltage=u + h) - b.residual(x, omega=omega, voltage=u - h)) / (2 * h)
    assert np.allclose(b.d_omega(x, omega=omega), d_om, atol=1e-8)
    assert np.allclose(b.d_voltage(x), d_u, atol=1e-8)


def test_small_sparse_models_are_assembled_dense():
    assert not Balance(SparseCopy(PolynomialModel(**TWO_DOF)), 3).sparse


def test_sparse_and_dense_paths_agree(sparse_always):
    model = PolynomialModel(**TWO_DOF)
    kw = dict(voltage=0.3, band_hz=(0.1, 0.3), harmonics=3)
    dense, sparse = frequency_response(model, **kw), frequency_response(SparseCopy(model), **kw)
    assert dense.success and sparse.success and dense.size == sparse.size
    assert np.allclose(dense.coefficients, sparse.coefficients, rtol=1e-9, atol=1e-12)
    assert np.array_equal(dense.stable, sparse.stable)
    assert [b.kind for b in dense.bifurcations] == [b.kind for b in sparse.bifurcations]


@pytest.fixture(scope="module")
def paper_mode():
    return hb.mode_oscillator(default_system(), 0)


def _nearest_root_error(osc, omega, voltage, amplitude):
    states = hb.harmonic_balance(osc, omega=omega, voltage=voltage)
    roots = states.modal_amplitude.ravel()
    k = np.nanargmin(np.abs(roots - amplitude))
    return abs(roots[k] - amplitude) / amplitude, bool(states.stable.ravel()[k])


def test_single_harmonic_frequency_path_is_the_polynomial_branches(paper_mode):
    osc = paper_mode.oscillator
    path = frequency_response(oscillator_model(osc), voltage=100.0, band_hz=(14.0, 17.0), harmonics=1)
    assert path.success and path.ending.value == "completed"
    for f, a, stable in zip(path.frequency_hz, path.amplitude_m, path.stable):
        err, poly_stable = _nearest_root_error(osc, 2 * math.pi * f, 100.0, a)
        assert err < 1e-11
        assert stable == poly_stable
    folds = [b.frequency_hz for b in path.bifurcations if b.kind == "fold"]
    reference = hb.frequency_response(osc, voltage=100.0, band_hz=(14.0, 17.0))
    jumps = np.array([j.frequency_hz for j in reference.jumps])
    # the path from the linear start has two folds; the polynomial also has a third, on a detached branch
    assert len(folds) == 2
    for f in folds:
        assert np.min(np.abs(jumps - f)) < 1e-9 * f


def test_single_harmonic_voltage_path_is_the_polynomial_branch(paper_mode):
    osc = paper_mode.oscillator
    path = voltage_response(oscillator_model(paper_mode), frequency_hz=15.58, voltage_max=100.0, harmonics=1)
    assert path.success and path.voltage_v[-1] == 100.0
    for u, a in zip(path.voltage_v[1:], path.amplitude_m[1:] / paper_mode.shape_at_point):
        assert _nearest_root_error(osc, 2 * math.pi * 15.58, u, a)[0] < 1e-11


def test_sparse_backbone_equals_the_dense_one():
    from piezobeam.mhb import backbone
    model = PolynomialModel(np.eye(2), np.zeros((2, 2)), [[1.5, -0.5], [-0.5, 1.5]],
                            [(0, 0.1, [3, 0]), (1, 0.1, [0, 3])], output=[1.0, 0.0])
    dense = backbone(model, mode=0, harmonics=5, amplitude_max=2.0)
    sparse = backbone(SparseCopy(model), mode=0, harmonics=5, amplitude_max=2.0)
    assert dense.success and sparse.success and dense.size == sparse.size
    assert np.allclose(dense.coefficients, sparse.coefficients, atol=1e-12)
