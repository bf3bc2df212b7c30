"""Ritz tensors (eq. 25) checked against closed forms, invariants and a second quadrature."""

import numpy as np
import pytest
from scipy.integrate import quad

from piezobeam.modal import exact_modes
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, load, segments

SYSTEMS = {
    "paper": default_system(),
    "one-sided": load("examples/one-sided.toml"),
    "shifted": load("examples/shifted.toml"),
}


@pytest.fixture(scope="module", params=list(SYSTEMS))
def four_modes(request):
    system = SYSTEMS[request.param]
    return system, reduced_model(system, modes=range(4))


def test_piezo_basis_diagonalises_mass_and_stiffness(four_modes):
    system, rom = four_modes
    omega = exact_modes(system, 4).omega
    np.testing.assert_allclose(rom.mass, np.eye(4), atol=1e-10)
    np.testing.assert_allclose(rom.stiffness, np.diag(omega**2), rtol=1e-10, atol=1e-10 * omega[-1] ** 2)


def test_tensor_symmetries(four_modes):
    _, rom = four_modes
    k3 = rom.cubic
    for perm in [(1, 0, 2, 3), (0, 2, 1, 3), (3, 1, 2, 0), (2, 3, 0, 1)]:
        np.testing.assert_allclose(k3, k3.transpose(perm), rtol=1e-12, atol=1e-12 * np.abs(k3).max())
    for t in (rom.quadratic, rom.parametric_quadratic):
        scale = max(np.abs(t).max(), 1e-300)
        for perm in [(1, 0, 2), (0, 2, 1), (2, 1, 0)]:
            np.testing.assert_allclose(t, t.transpose(perm), atol=1e-12 * scale)
    np.testing.assert_allclose(rom.parametric_linear, rom.parametric_linear.T,
                               atol=1e-12 * max(np.abs(rom.parametric_linear).max(), 1e-300))


def test_symmetric_layout_has_no_quadratic_terms():
    rom = reduced_model(SYSTEMS["paper"], modes=range(3))
    assert np.abs(rom.quadratic).max() == 0 and np.abs(rom.parametric_linear).max() == 0
    assert np.abs(reduced_model(SYSTEMS["shifted"], modes=range(3)).parametric_linear).max() > 0


def test_forcing_equals_slope_difference():
    """F_k = -Gamma0 [Phi_k'(x2) - Phi_k'(x1)]: eq. (27)'s f_k with Lagrange's sign."""
    system = default_system()
    rom = reduced_model(system, modes=range(5))
    (p,) = system.patches
    seg = [s for s in segments(system) if s.section.is_active][0]
    gamma0 = seg.section.moment_law[0, 1]
    slope = rom.shape_values(np.array([p.start, p.end]), 1)
    np.testing.assert_allclose(rom.forcing, -gamma0 * (slope[:, 1] - slope[:, 0]), rtol=1e-10)
    m = system.material("PIC151")
    b, hb, hc = 0.025, 0.003, 0.001
    assert gamma0 == pytest.approx(m.youngs_modulus * m.d31 * b * (hb + hc))


def test_single_mode_cubic_against_adaptive_quadrature():
    system = default_system().with_convention("consistent")
    rom = reduced_model(system, modes=(1,))
    seg = [s for s in segments(system) if s.section.is_active][0]
    def phi2(x):
        return rom.shape_values(np.array([x]), 2)[0, 0]
    ref = quad(lambda x: phi2(x) ** 4, seg.x0, seg.x1, epsabs=0, epsrel=1e-12)[0]
    mat = system.material("PIC151")
    coef = 2 / 5 * mat.youngs_modulus_2 * 0.025 * (0.0025**5 - 0.0015**5)  # 8 a3 of eq. (17)
    assert rom.cubic[0, 0, 0, 0] == pytest.approx(coef * ref, rel=1e-10)


def test_bare_basis_is_not_diagonal_but_converges_to_same_frequency():
    system = default_system()
    rom = reduced_model(system, modes=range(6), basis="bare")
    assert abs(rom.mass[0, 1]) > 1e-3
    w2 = np.linalg.eigvalsh(np.linalg.solve(np.linalg.cholesky(rom.mass),
                                            np.linalg.solve(np.linalg.cholesky(rom.mass), rom.stiffness).T))
    exact = exact_modes(system, 1).omega[0]
    # Rayleigh-Ritz: an upper bound that approaches the exact value
    assert exact <= np.sqrt(w2[0]) < exact * 1.01


def test_damping_is_rayleigh():
    system = default_system()
    rom = reduced_model(system, modes=range(3))
    d = system.damping
    np.testing.assert_allclose(rom.damping, d.alpha * rom.mass + d.beta * rom.stiffness)


def test_internal_force_is_gradient_of_potential():
    """r(p) = dV/dp with V = int H_L(kappa(p), U) dx, by central differences."""
    system = SYSTEMS["shifted"]
    rom = reduced_model(system, modes=range(3))
    segs = segments(system)
    xs, ws, ids = [], [], []
    g, w = np.polynomial.legendre.leggauss(40)
    for i, s in enumerate(segs):
        xs.append(0.5 * (s.x0 + s.x1) + 0.5 * s.length * g)
        ws.append(0.5 * s.length * w)
        ids += [i] * len(g)
    x, wq = np.concatenate(xs), np.concatenate(ws)
    dd = rom.shape_values(x, 2)

    def potential(p, U):
        kappa = p @ dd
        return sum(wq[j] * segs[ids[j]].section.enthalpy(kappa[j], U) for j in range(len(x)))

    p0 = np.array([2e-3, -1e-3, 5e-4])
    U = 80.0
    r = rom.internal_force(p0, U)
    h = 1e-7
    fd = np.array([(potential(p0 + h * e, U) - potential(p0 - h * e, U)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(r, fd, rtol=1e-6, atol=1e-8 * np.abs(r).max())


def test_quadrature_converged():
    system = SYSTEMS["shifted"]
    modal = exact_modes(system, 4)
    a = reduced_model(system, modes=range(4), modal=modal)
    b = reduced_model(system, modes=range(4), modal=modal, quadrature_points=16)
    for name in ("mass", "stiffness", "forcing", "cubic", "parametric_linear", "parametric_quadratic"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-11 * np.abs(y).max())


def test_shape_values_reject_points_off_the_beam():
    from piezobeam.errors import PiezobeamError

    rom = reduced_model(default_system(), modes=(0,))
    assert rom.shape_values(np.array([0.0, 0.4])).shape == (1, 2)
    with pytest.raises(PiezobeamError, match="outside the beam"):
        rom.shape_values(np.array([0.5]))


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_n_mode_model_restricted_to_one_mode_is_the_single_mode_model(name):
    """The 4-mode model on shape function k alone has exactly eq. (26)'s coefficients."""
    from piezobeam.hb import SingleModeOscillator

    system = SYSTEMS[name]
    full = reduced_model(system, modes=range(4))
    for k in range(4):
        one = reduced_model(system, modes=(k,))
        sub = full.restrict([k])
        for field in ("mass", "damping", "stiffness", "forcing", "quadratic", "cubic",
                      "parametric_linear", "parametric_quadratic"):
            a, b = getattr(sub, field), getattr(one, field)
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12 * max(np.abs(b).max(), 1e-300))
        osc_full = SingleModeOscillator.from_model(full, mode=k)
        osc_one = SingleModeOscillator.from_model(one)
        for coef in ("m", "d", "c", "eps1", "f", "g", "q", "h"):
            assert getattr(osc_full, coef) == pytest.approx(getattr(osc_one, coef), rel=1e-9, abs=1e-300)


def test_peak_strain_agrees_with_finite_elements_at_resonance():
    """Peak ceramic strain per unit p (inside the patch, one-sided at its edges) against FE."""
    from piezobeam.fem import FEModel, fe_response

    system = default_system()
    rom = reduced_model(system, modes=(0,))
    fe = fe_response(FEModel.from_system(system, elements=120), frequency_hz=15.5775, voltage=1.0, point=0.37)
    p = fe.amplitude_m / abs(rom.shape_values(np.array([0.37]))[0, 0])
    assert rom.peak_strain(np.array([p])) == pytest.approx(fe.peak_strain, rel=5e-3)
    # the largest curvature of mode 1 in the patch is at its clamped-side edge, outer fibre
    fibre = 0.5 * system.beam.thickness + system.patches[0].thickness
    inside = rom.shape_values(np.array([system.patches[0].start + 1e-6]), 2)[0, 0]
    assert rom.peak_strain(np.array([1.0])) == pytest.approx(fibre * abs(inside), rel=1e-4)
