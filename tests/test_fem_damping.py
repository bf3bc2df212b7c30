"""Non-linear material damping on the finite elements: the hook in fem_model, the exact
Jacobians against central differences, the energy balance of a balance state (voltage input =
Rayleigh + non-linear dissipation per cycle), and the FE amplitude against the Ritz model's."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel
from piezobeam.hb import mode_oscillator
from piezobeam.mhb import Balance
from piezobeam.mhb.fourier import fourier_basis
from piezobeam.mhb.models import fem_model, ritz_model
from piezobeam.mhb.models.fem_damping import MaterialDampingTerm
from piezobeam.mhb.models.fem_terms import FETermModel
from piezobeam.rom import reduced_model
from piezobeam.system import default_system

Z2, Z3 = 3e13, 1e12  # Pa s, Pa s^3: about a quarter of the dissipation at 30 V on resonance


def lossy(z2=Z2, z3=Z3):
    system = default_system().with_convention("consistent")
    mat = replace(system.material("PIC151"), youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0,
                  strain_damping_2=z2, rate_damping_3=z3)
    return system.with_materials(mat)


SYSTEM = lossy()
F1 = mode_oscillator(SYSTEM, 0, 0.37).natural_frequency_hz


def newton(model, omega, voltage, harmonics=3):
    """Newton on the balance until |dx| < 1e-8 |x|, or until the steps stall at the round-off
    floor (no longer halving, below 1e-6 |x|): on 48 elements the stiff DOFs put that floor at
    1e-9 to 1e-7 |x|, varying with the summation order of the force."""
    balance = Balance(model, harmonics)
    x = np.zeros(balance.size)
    previous = np.inf
    for _ in range(30):
        r, jac = balance.evaluate(x, omega=omega, voltage=voltage)
        jac = jac.toarray() if hasattr(jac, "toarray") else jac
        dx = np.linalg.solve(jac, r)
        x = x - dx
        size, scale = np.linalg.norm(dx), np.linalg.norm(x)
        if size < 1e-8 * scale or (size > 0.5 * previous and size < 1e-6 * scale):
            return balance, x
        previous = size
    raise AssertionError("Newton did not converge")


def amplitude(balance, x):
    return float(np.hypot(*balance.output_coefficients(x)[1:3]))


@pytest.fixture(scope="module")
def fe():
    return fem_model(FEModel.from_system(SYSTEM), point=0.37)


def damping_term(fe):
    return fe.term(MaterialDampingTerm)


def test_fem_model_wraps_only_lossy_systems(fe):
    assert isinstance(fe, FETermModel) and fe.rates == 1 and fe.degree == 3
    assert [type(t) for t in fe.terms] == [MaterialDampingTerm]
    plain = fem_model(FEModel.from_system(default_system()), point=0.37)
    assert not isinstance(plain, FETermModel)
    # quadrature weights times c_i summed = c_i times the patched length
    from piezobeam.system import section_at
    sec = section_at(SYSTEM, 0.2)
    patched = sum(p.end - p.start for p in SYSTEM.patches)
    loss = damping_term(fe).loss
    assert loss.c2.sum() == pytest.approx(sec.damping_moment_law[0] * patched, rel=1e-12)
    assert loss.c3.sum() == pytest.approx(sec.damping_moment_law[1] * patched, rel=1e-12)
    with pytest.raises(PiezobeamError, match="velocity"):
        fe.force(np.zeros((1, fe.n)), np.zeros(1))


def damping_force(fe, q, v):
    return damping_term(fe).force(q, None, v)


def test_jacobians_against_central_differences(fe):
    """The damping part of both Jacobians column by column (the base force's Jacobian is
    checked in test_mhb_models_fem.py; its K q cancellation spoils differences here)."""
    rng = np.random.default_rng(3)
    q, v = 1e-3 * rng.normal(size=(2, fe.n)), 0.1 * rng.normal(size=(2, fe.n))
    u = np.array([10.0, -20.0])
    rows, cols = fe.pattern
    jq = fe.force_jacobian(q, u, v) - fe.base.force_jacobian(q, u)
    jv, ja = fe.force_rate_jacobian(q, u, v)
    assert ja is None and np.abs(jq).max() > 0 and np.abs(jv).max() > 0
    for which, jac, x in ((0, jq, q), (1, jv, v)):
        dense = np.zeros((2, fe.n, fe.n))
        dense[:, rows, cols] = jac
        h = 1e-5 * np.abs(x).max()
        for j in range(fe.n):
            step = np.zeros_like(x)
            step[:, j] = h
            plus, minus = ((q + step, v), (q - step, v)) if which == 0 else ((q, v + step), (q, v - step))
            fd = (damping_force(fe, *plus) - damping_force(fe, *minus)) / (2 * h)
            np.testing.assert_allclose(dense[:, :, j], fd, rtol=1e-7, atol=1e-9 * np.abs(jac).max())


def test_energy_per_cycle_balances_the_voltage_input(fe):
    omega, voltage = 2 * np.pi * F1, 30.0
    balance, x = newton(fe, omega, voltage)
    X = balance.coefficients(x)
    fine = fourier_basis(balance.harmonics, 512)          # exact for the degree-4H power
    q, v = fine.synthesis @ X, omega * (fine.synthesis @ fine.derivative @ X)
    dt = 2 * np.pi / omega / 512
    power = damping_term(fe).power
    nonlinear = power(q, v).sum() * dt        # int (c2 k^2 k'^2 + c3 k'^4) dx dt
    rayleigh = np.einsum("Ni,ij,Nj->", v, fe.damping.toarray(), v) * dt
    supplied = -np.einsum("Ni,Ni->", v, fe.base.force(q, voltage * fine.cos_tau)) * dt
    assert nonlinear > 0.2 * supplied
    assert nonlinear + rayleigh == pytest.approx(supplied, rel=1e-8)
    # the same state's damping power from the force: v . f_d
    np.testing.assert_allclose(np.einsum("Ni,Ni->N", v, damping_force(fe, q, v)), power(q, v),
                               rtol=1e-10, atol=1e-12 * power(q, v).max())


def test_fe_amplitude_against_ritz_converging_with_modes(fe):
    """On resonance at 30 V the loss lowers the amplitude by a quarter; the FE (mesh-converged
    to 3e-6) and the Ritz amplitudes agree to 2e-4 with one mode and 5e-5 with seven."""
    omega, voltage = 2 * np.pi * F1, 30.0
    a_fe = amplitude(*newton(fe, omega, voltage))
    a_lin = amplitude(*newton(fe.base, omega, voltage))
    assert a_fe < 0.8 * a_lin
    fine = fem_model(FEModel.from_system(SYSTEM, elements=48), point=0.37)
    assert amplitude(*newton(fine, omega, voltage)) == pytest.approx(a_fe, rel=5e-6)
    errors = [amplitude(*newton(ritz_model(reduced_model(SYSTEM, modes=tuple(range(k))), point=0.37),
                                omega, voltage)) / a_fe - 1 for k in (1, 7)]
    assert abs(errors[0]) < 3e-4
    assert abs(errors[1]) < abs(errors[0]) / 3
