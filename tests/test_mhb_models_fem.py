"""The finite-element adapter checked against FEModel's forces and tangents, the enthalpy
it derives from, finite differences, and the Ritz model on the same beam."""

import numpy as np
import pytest

from piezobeam.fem import FEModel
from piezobeam.mhb.models import fem_model, ritz_model
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, load

POINT = 0.37
SYSTEMS = {"paper": default_system, "shifted": lambda: load("examples/shifted.toml")}


@pytest.fixture(scope="module", params=list(SYSTEMS))
def fe(request):
    return FEModel.from_system(SYSTEMS[request.param]())


def _states(fe, count=4, seed=2):
    """Smooth deflections (a few mm, curvatures well inside the law's range) and voltages."""
    rng = np.random.default_rng(seed)
    x = fe.mesh.nodes[fe.mesh.free_dofs // 2]
    shape = np.where(fe.mesh.free_dofs % 2 == 0, (x / 0.4) ** 2, 2 * x / 0.4**2)
    amp = rng.uniform(-4e-3, 4e-3, (count, 1))
    wiggle = 1e-5 * rng.normal(size=(count, fe.n))
    return amp * shape + wiggle, rng.uniform(-100.0, 100.0, count)


def test_force_is_internal_force_less_linear_stiffness(fe):
    model = fem_model(fe, point=POINT)
    q, u = _states(fe)
    expected = np.array([fe.internal_force(qi, ui) - fe.stiffness @ qi for qi, ui in zip(q, u)])
    np.testing.assert_allclose(model.force(q, u), expected, rtol=0,
                               atol=1e-12 * np.abs(fe.internal_force(q, u)).max())
    # the linear part is gone: at a tiny state without voltage, force is O(q^2)
    small = 1e-9 * q[:1]
    assert np.abs(model.force(small, np.zeros(1))).max() < 1e-9 * np.abs(fe.stiffness @ small[0]).max()


def test_force_is_the_gradient_of_the_enthalpy(fe):
    """force = d/dq [Pi(q, U) - q^T K q / 2], Pi from the enthalpy law (eq. 8), by differences."""
    model = fem_model(fe, point=POINT)
    q, u = _states(fe, count=2)
    h = 1e-7 * np.abs(q).max()
    for qi, ui in zip(q, u):
        def potential(x, ui=ui):
            return fe.enthalpy(x, ui) - 0.5 * x @ (fe.stiffness @ x)
        grad = np.array([(potential(qi + h * e) - potential(qi - h * e)) / (2 * h) for e in np.eye(fe.n)])
        force = model.force(qi[None], np.array([ui]))[0]
        np.testing.assert_allclose(force, grad, rtol=0, atol=1e-6 * np.abs(force).max())


def test_jacobian_is_tangent_less_stiffness_and_matches_differences(fe):
    model = fem_model(fe, point=POINT)
    q, u = _states(fe)
    jac = model.force_jacobian(q, u)
    rows, cols = model.pattern
    for qi, ui, ji in zip(q, u, jac):
        reference = (fe.tangent(qi, ui) - fe.stiffness).toarray()
        np.testing.assert_allclose(ji, reference[rows, cols], rtol=0, atol=1e-12 * np.abs(fe.tangent(qi, ui)).max())
        outside = reference.copy()
        outside[rows, cols] = 0.0
        assert not outside.any()
    h = 1e-7 * np.abs(q).max()
    fd = np.stack([(model.force(q + h * e, u) - model.force(q - h * e, u)) / (2 * h) for e in np.eye(fe.n)],
                  axis=-1)
    np.testing.assert_allclose(jac, fd[:, rows, cols], rtol=0, atol=1e-6 * np.abs(jac).max())


def test_pattern_is_banded_and_unique(fe):
    model = fem_model(fe, point=POINT)
    rows, cols = model.pattern
    assert np.abs(rows - cols).max() == 3
    assert len(set(zip(rows.tolist(), cols.tolist()))) == len(rows)
    assert fe.tangent(np.zeros(fe.n), 50.0).nnz <= len(rows)


def test_degree_is_the_polynomial_degree_in_q_and_u(fe):
    model = fem_model(fe, point=POINT)
    q, u = _states(fe, count=1)
    d = model.degree
    samples = np.array([model.force(t * q, t * u)[0] for t in range(d + 2)])
    assert np.abs(np.diff(samples, n=d, axis=0)).max() > 1e-6 * np.abs(samples).max()
    np.testing.assert_allclose(np.diff(samples, n=d + 1, axis=0), 0.0, atol=1e-9 * np.abs(samples).max())
    assert d == 3


def test_output_interpolates_the_deflection():
    fe = FEModel.from_system(default_system())
    node = int(np.argmin(np.abs(fe.mesh.nodes - 0.2)))
    x = float(fe.mesh.nodes[node])
    model = fem_model(fe, point=x)
    dof = int(np.flatnonzero(fe.mesh.free_dofs == 2 * node)[0])
    expected = np.zeros(fe.n)
    expected[dof] = 1.0
    np.testing.assert_allclose(model.output, expected, atol=1e-12)
    # a cubic deflection is reproduced exactly between the nodes
    xs = fe.mesh.nodes[fe.mesh.free_dofs // 2]
    q = np.where(fe.mesh.free_dofs % 2 == 0, xs**3, 3 * xs**2)
    assert fem_model(fe, point=POINT).output @ q == pytest.approx(POINT**3, rel=1e-12)


def test_linear_response_agrees_with_ritz():
    """Near mode 1 the linear FRF at the point: 4-mode Ritz vs. the paper mesh.

    At resonance mode 1 dominates and both agree closely; off resonance the Ritz sum
    converges slowly under the patch's concentrated moments (0.2 % at half the frequency).
    """
    system = default_system()
    fe = fem_model(FEModel.from_system(system), point=POINT)
    rom = reduced_model(system, modes=range(4))
    ritz = ritz_model(rom, point=POINT)
    load_fe = -fe.force(np.zeros((1, fe.n)), np.ones(1))[0]   # the U-term: f_int(0, U) = -U load
    load_ritz = -ritz.force(np.zeros((1, 4)), np.ones(1))[0]
    np.testing.assert_allclose(load_ritz, rom.forcing)
    omega1 = np.sqrt(rom.stiffness[0, 0] / rom.mass[0, 0])
    for ratio, rel in ((0.5, 3e-3), (0.98, 1e-3), (1.0, 1e-5), (1.02, 1e-3)):
        w = ratio * omega1
        def amplitude(m, w=w):
            dyn = m.stiffness - w**2 * m.mass + 1j * w * m.damping
            dyn = dyn.toarray() if hasattr(dyn, "toarray") else dyn
            rhs = load_fe if m is fe else load_ritz
            return abs(m.output @ np.linalg.solve(dyn, rhs))
        assert amplitude(fe) == pytest.approx(amplitude(ritz), rel=rel)


def test_point_off_the_beam_is_refused():
    from piezobeam.errors import PiezobeamError

    with pytest.raises(PiezobeamError):
        fem_model(FEModel.from_system(default_system()), point=-0.1)


# -- through the balance (piezobeam.mhb) -----------------------------------------------------------
# The engine's Newton tolerance is on the scaled unknowns; on the FE DOFs (metres and radians
# mixed, K spanning many decades) its default of 1e-10 is at the round-off floor near
# resonance, so these runs ask for 1e-8.
FE_TOLERANCE = 1e-8


@pytest.mark.slow
def test_fe_balance_matches_the_fe_harmonic_balance():
    """The generic balance on the FE adapter vs. piezobeam.fem.harmonic's own FE balance."""
    from piezobeam.fem.harmonic import harmonic_balance
    from piezobeam.mhb import frequency_response

    fe = FEModel.from_system(default_system())
    path = frequency_response(fem_model(fe, point=POINT), voltage=10.0, band_hz=(15.3, 15.8), harmonics=3,
                              stability=False, tolerance=FE_TOLERANCE)
    assert path.success, path.message
    peak = int(np.argmax(path.amplitude_m))
    for j in (0, path.size // 3, peak, path.size - 1):
        reference = harmonic_balance(fe, omega=2 * np.pi * path.frequency_hz[j], voltage=10.0, harmonics=3)
        assert reference.success
        np.testing.assert_allclose(path.coefficients[j], reference.coefficients, rtol=0,
                                   atol=1e-7 * np.abs(reference.coefficients).max())
        assert path.amplitude_m[j] == pytest.approx(reference.amplitude(POINT), rel=1e-7)


@pytest.mark.slow
def test_fe_and_ritz_frequency_responses_agree_on_the_paper_mesh():
    """15 V near mode 1 (peak strain ~5e-5): the non-linear peak of the paper mesh against
    Ritz models of 4 and 8 modes, which converge towards it; both well off the linear peak."""
    from piezobeam.mhb import frequency_response

    system = default_system()
    band, voltage = (15.2, 15.8), 15.0

    def peak(model):
        path = frequency_response(model, voltage=voltage, band_hz=band, harmonics=3, stability=False,
                                  tolerance=FE_TOLERANCE)
        assert path.success, path.message
        i = int(np.argmax(path.amplitude_m))
        return path.frequency_hz[i], path.amplitude_m[i]

    f_fe, a_fe = peak(fem_model(FEModel.from_system(system), point=POINT))
    rom = reduced_model(system, modes=range(8))
    f4, a4 = peak(ritz_model(rom.restrict(range(4)), point=POINT))
    f8, a8 = peak(ritz_model(rom, point=POINT))
    output = ritz_model(rom, point=POINT).output
    linear = max(abs(voltage * output @ np.linalg.solve(rom.stiffness - w * w * rom.mass + 1j * w * rom.damping,
                                                         rom.forcing))
                 for w in 2 * np.pi * np.linspace(*band, 3001))
    assert abs(a8 - a_fe) < abs(a4 - a_fe)
    assert a8 == pytest.approx(a_fe, rel=5e-3)
    assert f8 == pytest.approx(f_fe, rel=1e-4)
    assert linear - a_fe > 0.02 * a_fe   # the softening lowers the peak by more than the models differ
