"""Electrostriction: the enthalpy term, its section moment, the Ritz forcing F_E, the
symmetric layout's cancellation, and the mean and 2 Omega against time integration."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from piezobeam.errors import ConfigError, PiezobeamError
from piezobeam.integrate import simulate
from piezobeam.mhb.models.ritz import ritz_model
from piezobeam.rom import reduced_model
from piezobeam.rom.electrostriction import (
    linear_electrostrictive_response,
    periodic_state,
    rival_coefficient,
    with_electrostriction,
)
from piezobeam.system import default_system, load, section_at
from piezobeam.system.files import dumps, loads

M31 = -2e-17  # m^2/V^2
SHIFTED = load("examples/shifted.toml")
POINT = 0.37


def test_enthalpy_gives_the_free_strain_quadratic_in_the_field():
    mat = replace(SHIFTED.material("PIC151"), d31=0.0, d31_1=0.0, d31_2=0.0, youngs_modulus_1=0.0,
                  youngs_modulus_2=0.0, electrostriction_31=M31)
    law = mat.enthalpy()
    E = 3e4
    # stress-free strain of T = E0 S - E0 M E^2 is S = M E^2, for either sign of E
    for e in (E, -E):
        assert law.stress(M31 * e * e, e) == pytest.approx(0.0, abs=1e-12 * mat.youngs_modulus * abs(M31) * E * E)
        assert law.stress(0.0, e) == pytest.approx(-mat.youngs_modulus * M31 * E * E, rel=1e-12)


def test_section_moment_against_direct_integration_one_sided():
    system = with_electrostriction(load("examples/one-sided.toml"), M31)
    sec = section_at(system, 0.03)
    beam, patch = system.beam, system.patches[0]
    mat = system.material(patch.material)
    # neutral axis and the moment of the electrostrictive stress T = -E0 M (U/h)^2, by quad
    h, hc = beam.thickness, patch.thickness
    ea = beam.youngs_modulus * h + mat.youngs_modulus * hc
    zn = mat.youngs_modulus * hc * (h / 2 + hc / 2) / ea
    U = 50.0
    stress = -mat.youngs_modulus * M31 * (U / hc) ** 2
    # M = -int b z T dz with S = -z kappa, so dH/dkappa = -int b (z - zn) T dz
    moment = -beam.width * quad(lambda z: (z - zn) * stress, h / 2, h / 2 + hc)[0]
    assert sec.neutral_axis == pytest.approx(zn, rel=1e-12)
    assert sec.moment(0.0, U) - sec.moment(0.0, 0.0) - U * sec.moment_law[0, 1] == pytest.approx(moment, rel=1e-10)


def test_symmetric_pair_cancels_and_shift_or_one_face_does_not():
    symmetric = reduced_model(with_electrostriction(default_system(), M31), modes=range(3))
    shifted = reduced_model(with_electrostriction(SHIFTED, M31), modes=range(3))
    scale = abs(shifted.forcing_quadratic).max()
    assert scale > 0
    assert abs(symmetric.forcing_quadratic).max() <= 1e-12 * scale


def test_polarity_and_mirror_invariants():
    """The field enters squared: reversing a layer's polarity flips F but not F_E; mirroring
    the layout about the mid-plane (top <-> bottom) flips F_E."""
    base = with_electrostriction(SHIFTED, M31)
    flipped = replace(base, patches=tuple(replace(p, polarity=-1) for p in base.patches))
    mirrored = replace(base, patches=tuple(replace(p, faces={"top": "bottom", "bottom": "top"}[p.faces])
                                           for p in base.patches))
    r0, r1, r2 = (reduced_model(s, modes=range(3)) for s in (base, flipped, mirrored))
    np.testing.assert_allclose(r1.forcing_quadratic, r0.forcing_quadratic, rtol=1e-12)
    np.testing.assert_allclose(r1.forcing, -r0.forcing, rtol=1e-12)
    np.testing.assert_allclose(r2.forcing_quadratic, -r0.forcing_quadratic, rtol=1e-9,
                               atol=1e-12 * abs(r0.forcing_quadratic).max())


def test_linear_mean_and_second_harmonic_against_time_integration():
    """Only electrostriction (every other non-linear coefficient zero): the mean and 2 Omega of
    the closed form against RK4."""
    mat = replace(SHIFTED.material("PIC151"), youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0,
                  d31_2=0.0, electrostriction_31=M31)
    rom = reduced_model(SHIFTED.with_materials(mat), modes=(0, 1))
    f, U = 9.0, 100.0
    mean, second = linear_electrostrictive_response(rom, POINT, frequency_hz=f, voltage=U)
    sim = simulate(rom, point=POINT, frequency_hz=f, voltage=U, harmonics=3, tol=1e-10)
    assert sim.success
    assert sim.harmonics[0] == pytest.approx(mean, rel=1e-5)
    assert sim.harmonics[2] == pytest.approx(second, rel=1e-5)
    assert sim.harmonics[3] <= 1e-8 * sim.harmonics[1]  # linear otherwise: no 3 Omega


@pytest.mark.slow
def test_nonlinear_balance_against_time_integration_shifted():
    rom = reduced_model(with_electrostriction(SHIFTED, M31), modes=(0, 1))
    f, U = 15.5268, 30.0
    hb = periodic_state(ritz_model(rom, point=POINT), frequency_hz=f, voltage=U, harmonics=5)
    sim = simulate(rom, point=POINT, frequency_hz=f, voltage=U, harmonics=5, tol=1e-10)
    assert hb.success and sim.success
    assert hb.harmonics[0] == pytest.approx(sim.harmonics[0], rel=1e-3)
    for k in (1, 2, 3):
        assert hb.harmonics[k] == pytest.approx(sim.harmonics[k], rel=1e-3)


def test_steady_model_derivatives_by_complex_step():
    rom = reduced_model(with_electrostriction(SHIFTED, M31), modes=(0, 1))
    model = ritz_model(rom, point=POINT)
    assert model.degree == 3 and model.rates == 0
    rng = np.random.default_rng(1)
    q, u = rng.normal(size=(4, 2)) * 1e-3, rng.normal(size=4) * 50
    h = 1e-30
    dfdu = model.force(q, u + 1j * h).imag / h
    np.testing.assert_allclose(model.force_voltage(q, u), dfdu, rtol=1e-10)


def test_rival_coefficient_is_checked_and_symmetric_in_size():
    r = rival_coefficient(SHIFTED, frequency_hz=15.5268, voltage=10.0)
    assert r.success, r.message
    lo, hi = r.coefficients
    assert lo < 0 < hi
    # far from the E_c^(1)/gamma_1 2 Omega (tiny here), the two roots have nearly equal size
    assert abs(lo + hi) <= 0.05 * hi
    assert r.to_dict()["coefficients_m2_per_V2"] == [lo, hi]


def test_rival_coefficient_against_time_integration_and_the_closed_form():
    """RK4 at each coefficient gives |w_2| = |w_3| at the point; the slope d|w_2|/d|M_31| is
    that of the linear closed form K(2 Omega)^-1 F_E U0^2 / 2 (linear in M_31), up to the
    coupling of 2 Omega with the fundamental through the quadratic terms."""
    f, U = 15.5268, 10.0
    r = rival_coefficient(SHIFTED, frequency_hz=f, voltage=U)
    assert r.success, r.message
    assert r.counters == {"evaluations": 5, "iterations": r.iterations} and r.iterations > 0
    for m in r.coefficients:
        rom = reduced_model(with_electrostriction(SHIFTED, m), modes=(0, 1))
        sim = simulate(rom, point=SHIFTED.default_point, frequency_hz=f, voltage=U, harmonics=4, tol=1e-10)
        assert sim.success
        assert sim.harmonics[2] / sim.harmonics[3] == pytest.approx(1.0, abs=1e-3)
        _, second = linear_electrostrictive_response(rom, SHIFTED.default_point, frequency_hz=f, voltage=U)
        assert r.second_per_coefficient == pytest.approx(second / abs(m), rel=1e-3)
        assert r.second_harmonic(m) == pytest.approx(r.third_without, rel=1e-3)
    # the 2 Omega without electrostriction is far below 3 Omega, so the roots are the
    # closed form's third / slope to first order in second_without / third_without
    bound = r.second_without / r.second_per_coefficient
    np.testing.assert_allclose(np.abs(r.coefficients), r.third_without / r.second_per_coefficient,
                               atol=1.01 * bound)


def test_rival_coefficient_of_the_symmetric_pair_has_no_solution():
    """The mirrored pair cancels F_E exactly: |w_2| does not depend on M_31 and no coefficient exists."""
    r = rival_coefficient(default_system(), frequency_hz=15.5, voltage=10.0)
    assert not r.success and r.balances_converged and r.status.value == "no_solution"
    assert np.isnan(r.coefficients).all() and r.second_per_coefficient == 0.0
    assert r.to_dict()["coefficients_m2_per_V2"] == [None, None]


def test_spectrum_of_the_linear_electrostrictive_model_is_the_closed_form():
    """Every other non-linear coefficient zero: the balance's phasors are those of the linear
    responses to U F cos(Omega t) and U^2 F_E (1 + cos 2 Omega t) / 2, magnitude and phase."""
    mat = replace(SHIFTED.material("PIC151"), youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0,
                  d31_2=0.0, electrostriction_31=M31)
    rom = reduced_model(SHIFTED.with_materials(mat), modes=(0, 1))
    f, U = 9.0, 100.0
    s = periodic_state(ritz_model(rom, point=POINT), frequency_hz=f, voltage=U, harmonics=3)
    assert s.success and s.status.value == "success" and s.counters == {"iterations": s.iterations}
    phi = rom.shape_values(np.array([POINT]))[:, 0]
    w = 2 * np.pi * f

    def response(k, force):
        return phi @ np.linalg.solve(rom.stiffness - (k * w) ** 2 * rom.mass + 1j * k * w * rom.damping, force)

    expected = [response(0, rom.forcing_quadratic * U**2 / 2), response(1, rom.forcing * U),
                response(2, rom.forcing_quadratic * U**2 / 2)]
    np.testing.assert_allclose(s.phasors[:3], expected, rtol=1e-9)
    assert abs(s.phasors[3]) <= 1e-9 * abs(expected[1])
    np.testing.assert_allclose(s.harmonics[:3], [expected[0].real, abs(expected[1]), abs(expected[2])], rtol=1e-9)
    np.testing.assert_allclose(s.phase[1:3], np.angle(expected[1:]), atol=1e-9)
    # w(t) = mean + sum_k harmonics[k] cos(k Omega t + phase[k]) at one instant, against the phasors
    t = 0.013
    k = np.arange(s.harmonics.size)
    direct = np.real(np.sum(s.phasors * np.exp(1j * k * w * t)))
    assert s.harmonics[0] + np.sum(s.harmonics[1:] * np.cos(k[1:] * w * t + s.phase[1:])) == pytest.approx(direct)


def test_electrostriction_functions_refuse_a_positional_frequency():
    rom = reduced_model(with_electrostriction(SHIFTED, M31), modes=(0,))
    model = ritz_model(rom, point=POINT)
    for call in (lambda: periodic_state(model, 15.5, 10.0), lambda: rival_coefficient(SHIFTED, 15.5, 10.0),
                 lambda: linear_electrostrictive_response(rom, POINT, 15.5, 10.0)):
        with pytest.raises(PiezobeamError, match=r"frequency_hz= \(Hz\)"):
            call()
    # omega= is the same state as frequency_hz=
    a = periodic_state(model, frequency_hz=15.5, voltage=10.0, harmonics=2)
    b = periodic_state(model, omega=2 * np.pi * 15.5, voltage=10.0, harmonics=2)
    np.testing.assert_allclose(b.phasors, a.phasors, rtol=1e-12)
    for bad, field in (({"frequency_hz": -1.0}, "frequency_hz"), ({"frequency_hz": 15.5, "harmonics": 0}, "harmonics"),
                       ({"frequency_hz": 15.5, "voltage_steps": 2.5}, "voltage_steps")):
        with pytest.raises(PiezobeamError, match=field):
            periodic_state(model, voltage=10.0, **bad)


def test_file_key_round_trip_and_errors():
    text = dumps(with_electrostriction(SHIFTED, M31))
    assert "electrostriction_31" in text
    assert loads(text).material("PIC151").electrostriction_31 == M31
    assert "electrostriction_31" not in dumps(SHIFTED)
    bad = text.replace(f"electrostriction_31 = {M31!r}", 'electrostriction_31 = "1 V"')
    with pytest.raises(ConfigError, match=r"b\.toml.*materials\.PIC151\.electrostriction_31"):
        loads(bad, source="b.toml")
    huge = text.replace(f"electrostriction_31 = {M31!r}", "electrostriction_31 = 1.0")
    with pytest.raises(ConfigError, match=r"materials\.PIC151\.electrostriction_31.*physical range"):
        loads(huge, source="b.toml")


def test_engine_voltage_path_uses_force_voltage_and_matches_time_integration():
    """The engine's voltage continuation (dR/dU from force_voltage, quadratic in u) ends on
    the state RK4 settles on: mean, 1, 2 and 3 Omega."""
    from piezobeam import mhb

    rom = reduced_model(with_electrostriction(SHIFTED, M31), modes=(0, 1))
    f = 15.5268
    path = mhb.voltage_response(ritz_model(rom, point=POINT), frequency_hz=f, voltage_max=30.0, harmonics=5)
    assert path.success and path.voltage_v[-1] == pytest.approx(30.0)
    sim = simulate(rom, point=POINT, frequency_hz=f, voltage=30.0, harmonics=5, tol=1e-10)
    np.testing.assert_allclose(path.harmonics_m[-1][:4], np.abs(sim.harmonics[:4]), rtol=2e-3)


def test_finite_elements_static_electrostrictive_deflection_against_ritz():
    """The FE internal force carries the U^2 column of the section law: its static response to
    the even part in U (electrostriction alone) against the Ritz K^-1 F_E U^2, converging in
    the number of modes; the FE load per volt is unchanged by M_31."""
    import scipy.sparse.linalg as sla

    from piezobeam.fem.model import FEModel

    system = with_electrostriction(SHIFTED, M31)
    U = 100.0
    fe = FEModel.from_system(system, elements=40)
    z = np.zeros(fe.n)
    even = 0.5 * (fe.internal_force(z, U) + fe.internal_force(z, -U)) - fe.internal_force(z, 0.0)
    w_fe = (fe.interpolation([POINT]) @ sla.spsolve(fe.stiffness.tocsc(), -even))[0]
    errors = []
    for n in (6, 16):
        rom = reduced_model(system, modes=range(n))
        w = rom.shape_values(np.array([POINT]))[:, 0] @ np.linalg.solve(rom.stiffness, rom.forcing_quadratic * U**2)
        errors.append(abs(w / w_fe - 1))
    assert errors[1] < 2e-3 and errors[1] < errors[0]
    np.testing.assert_allclose(fe.load, FEModel.from_system(SHIFTED, elements=40).load, rtol=1e-12,
                               atol=1e-12 * np.abs(fe.load).max())


def test_finite_element_adapter_voltage_derivative_is_exact():
    """The FE steady-state adapter's d force / d u against a difference of a different step
    (both exact for a force quadratic in u) and against the electrostriction-free load."""
    from piezobeam.fem.model import FEModel
    from piezobeam.mhb.models import fem_model

    fe = FEModel.from_system(with_electrostriction(SHIFTED, M31), elements=20)
    model = fem_model(fe, point=POINT)
    rng = np.random.default_rng(3)
    q, u = rng.normal(size=(3, fe.n)) * 1e-5, np.array([-40.0, 0.0, 75.0])
    wide = (model.force(q, u + 10.0) - model.force(q, u - 10.0)) / 20.0
    np.testing.assert_allclose(model.force_voltage(q, u), wide, rtol=1e-9, atol=1e-12 * np.abs(wide).max())
    # at q = 0 the derivative is -load - 2 u (even part per V^2)
    z = np.zeros((1, fe.n))
    even = 0.5 * (model.force(z, np.array([1.0])) + model.force(z, np.array([-1.0]))) - model.force(z, np.zeros(1))
    np.testing.assert_allclose(model.force_voltage(z, np.array([30.0]))[0], -fe.load + 60.0 * even[0],
                               rtol=1e-9, atol=1e-12 * np.abs(fe.load).max())
