"""Non-linear material damping zeta_2 S^2 S' + zeta_3 S'^3: section law, Ritz tensors, the
loss factor, the energy per cycle against the balance's closed form, HB against RK4, the
steady-state adapter's derivatives, and bad input."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from piezobeam.errors import ConfigError, PiezobeamError
from piezobeam.hb import SingleModeOscillator, harmonic_balance, mode_oscillator
from piezobeam.integrate import simulate
from piezobeam.mhb.models.ritz import ritz_model
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, section_at
from piezobeam.system.files import dumps, loads

Z2, Z3 = 3e11, 1e10  # Pa s, Pa s^3


def lossy(system, z2=Z2, z3=Z3, linear=True):
    mat = system.material("PIC151")
    if linear:
        mat = replace(mat, youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0)
    return system.with_materials(replace(mat, strain_damping_2=z2, rate_damping_3=z3))


PAPER = lossy(default_system().with_convention("consistent"))


def test_section_damping_law_by_quadrature():
    sec = section_at(PAPER, 0.2)
    b, h, hc = PAPER.beam.width, PAPER.beam.thickness, PAPER.patches[0].thickness
    i4 = 2 * b * quad(lambda z: z**4, h / 2, h / 2 + hc)[0]
    np.testing.assert_allclose(sec.damping_moment_law, [Z2 * i4, Z3 * i4], rtol=1e-12)
    assert not section_at(PAPER, 0.05).damping_moment_law.any()  # bare beam: no loss


def test_tensors_are_the_quartic_integral_and_scale_with_the_coefficients():
    rom = reduced_model(PAPER, modes=(0, 1))
    ref = reduced_model(lossy(PAPER, 2 * Z2, 0.0), modes=(0, 1))
    np.testing.assert_allclose(ref.damping_displacement, 2 * rom.damping_displacement, rtol=1e-12)
    assert not ref.damping_rate.any()
    np.testing.assert_allclose(rom.damping_rate, rom.damping_displacement * Z3 / Z2, rtol=1e-12)
    # C2[k,k,k,k] = c_2 int Phi''^4 over the patch, by adaptive quadrature of the shapes
    sec = section_at(PAPER, 0.2)
    p = PAPER.patches[0]
    phi2 = lambda x: float(rom.shape_values(np.array([x]), 2)[0, 0])  # noqa: E731
    direct = sec.damping_moment_law[0] * quad(lambda x: phi2(x) ** 4, p.start, p.end, limit=200)[0]
    assert rom.damping_displacement[0, 0, 0, 0] == pytest.approx(direct, rel=1e-8)
    for perm in [(0, 2, 1, 3), (0, 1, 3, 2), (3, 1, 2, 0)]:
        np.testing.assert_allclose(rom.damping_displacement, rom.damping_displacement.transpose(perm),
                                   rtol=1e-12, atol=1e-14 * abs(rom.damping_displacement).max())


def test_loss_factor_against_the_cycle_integral_of_the_stress():
    mat = PAPER.material("PIC151")
    Sa, w = 2e-4, 98.0
    t = np.linspace(0, 2 * np.pi / w, 20001)
    S, dS = Sa * np.cos(w * t), -Sa * w * np.sin(w * t)
    work = np.trapezoid((Z2 * S**2 * dS + Z3 * dS**3) * dS, t)
    eta = work / (2 * np.pi * 0.5 * mat.youngs_modulus * Sa**2)
    assert mat.loss_factor(Sa, omega=w) == pytest.approx(eta, rel=1e-8)
    assert mat.loss_factor(2 * Sa, omega=w) == pytest.approx(4 * mat.loss_factor(Sa, omega=w))  # rises as S_a^2


def _cycle(osc, omega, U, periods=400):
    """The steady cycle of eq. (26) by scipy's DOP853, from the single-harmonic state."""
    st = harmonic_balance(osc, omega=omega, voltage=U)
    A, phi = st.modal_amplitude[0], st.phase[0]
    y0 = [A * np.cos(phi), A * omega * np.sin(phi)]
    T = 2 * np.pi / omega
    sol = solve_ivp(osc.rhs, (0, periods * T), y0, args=(omega, U), method="DOP853", rtol=1e-11,
                    atol=1e-14, dense_output=True)
    t = periods * T - T + np.linspace(0, T, 4001)
    p, v = sol.sol(t)
    return A, t, p, v


@pytest.mark.parametrize("U", [10.0, 100.0])
def test_energy_per_cycle_and_amplitude_against_time_integration(U):
    mo = mode_oscillator(PAPER, 0, 0.37)
    osc = mo.oscillator
    assert osc.mu2 > 0 and osc.mu3 > 0
    omega = mo.natural_omega
    A, t, p, v = _cycle(osc, omega, U)
    dissipated = np.trapezoid((osc.d + osc.mu2 * p**2 + osc.mu3 * v**2) * v * v, t)
    supplied = np.trapezoid(osc.f * U * np.cos(omega * t) * v, t)
    fundamental = 2 * abs(np.trapezoid(p * np.exp(-1j * omega * t), t)) / (t[-1] - t[0])
    assert dissipated == pytest.approx(supplied, rel=1e-6)           # the cycle is steady
    assert fundamental == pytest.approx(A, rel=1e-4)                  # HB amplitude
    assert osc.dissipated_per_cycle(A, omega=omega) == pytest.approx(dissipated, rel=1e-4)  # closed form
    linear = osc.linear_amplitude(omega=omega, voltage=U)
    assert A < linear  # the loss grows with amplitude


def test_ritz_time_integration_against_the_balance():
    mo = mode_oscillator(PAPER, 0, 0.37)
    rom = reduced_model(PAPER, modes=(0,))
    U = 100.0
    A = harmonic_balance(mo.oscillator, omega=mo.natural_omega, voltage=U).modal_amplitude[0]
    sim = simulate(rom, point=0.37, frequency_hz=mo.natural_frequency_hz, voltage=U, harmonics=3, tol=1e-10)
    assert sim.success
    assert sim.harmonics[1] == pytest.approx(A * abs(mo.shape_at_point), rel=1e-5)
    # at the natural frequency (eps1 = g = 0) the balance is A d_eq(A) Omega = f U0: a cubic in A
    o, w = mo.oscillator, mo.natural_omega
    cubic = np.roots([w * (0.25 * o.mu2 + 0.75 * o.mu3 * w * w), 0.0, w * o.d, -o.f * U])
    assert A == pytest.approx(cubic[np.abs(cubic.imag) < 1e-12].real.max(), rel=1e-9)
    assert A < 0.95 * o.linear_amplitude(omega=w, voltage=U)


def test_steady_adapter_derivatives_by_complex_step():
    model = ritz_model(reduced_model(PAPER, modes=(0, 1)), point=0.37)
    assert model.rates == 1 and model.degree == 3
    rng = np.random.default_rng(2)
    q, v, u = rng.normal(size=(3, 2)) * 1e-3, rng.normal(size=(3, 2)) * 0.1, rng.normal(size=3) * 30
    h = 1e-30
    jq = np.stack([model.force(q + 1j * h * np.eye(2)[l], u, v).imag / h for l in range(2)], -1)
    jv = np.stack([model.force(q, u, v + 1j * h * np.eye(2)[l]).imag / h for l in range(2)], -1)
    np.testing.assert_allclose(model.force_jacobian(q, u, v), jq.reshape(3, 4), rtol=1e-10)
    dv, da = model.force_rate_jacobian(q, u, v)
    assert da is None
    np.testing.assert_allclose(dv, jv.reshape(3, 4), rtol=1e-10)
    # conservative part: no damping; and the rate-free call is refused, not silently wrong
    np.testing.assert_allclose(model.conservative_force(q, u), model.force(q, u, np.zeros_like(v)))
    with pytest.raises(PiezobeamError, match="velocity"):
        model.force(q, u)


def test_balance_polynomial_with_nonlinear_damping_matches_the_residual():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0, g=0.3, mu2=0.05, mu3=0.02)
    st = harmonic_balance(osc, omega=np.linspace(0.8, 1.3, 11), voltage=0.05)
    from piezobeam.hb.balance import balance_residual
    ok = np.isfinite(st.modal_amplitude)
    A, ph = st.modal_amplitude[ok], st.phase[ok]
    w = np.broadcast_to(st.omega[:, None], st.modal_amplitude.shape)[ok]
    r = balance_residual(osc, omega=w, voltage=0.05, a=A * np.cos(ph), b=A * np.sin(ph))
    assert np.abs(r).max() <= 1e-10


def test_file_keys_and_negative_loss_refused():
    text = dumps(PAPER)
    assert loads(text).material("PIC151").rate_damping_3 == Z3
    bad = text.replace(f"strain_damping_2 = {Z2!r}", "strain_damping_2 = -1.0")
    with pytest.raises(ConfigError, match=r"s\.toml: materials\.PIC151\.strain_damping_2: must not be negative"):
        loads(bad, source="s.toml")
    units = text.replace(f"rate_damping_3 = {Z3!r}", 'rate_damping_3 = "1e10 Pa*s"')
    with pytest.raises(ConfigError, match=r"materials\.PIC151\.rate_damping_3"):
        loads(units, source="s.toml")


def test_engine_path_and_both_integrators_agree_with_damping():
    """Two modes, material cubic terms and the non-linear damping: a point of the engine's
    frequency path (rates = 1: force(q, u, v)) against the compiled RK4 (rate monomials
    packed in the kernel) and the engine's own solve_ivp integrator of the adapter."""
    from piezobeam import mhb

    system = lossy(default_system().with_convention("consistent"), linear=False)
    rom = reduced_model(system, modes=(0, 1))
    model = ritz_model(rom, point=0.37)
    f = mode_oscillator(system, 0, 0.37).natural_frequency_hz
    path = mhb.frequency_response(model, voltage=30.0, band_hz=(0.99 * f, 1.01 * f), harmonics=5)
    assert path.success
    # the stable state of largest amplitude (on the resonant branch, past the softening fold)
    i = int(np.argmax(np.where(path.stable, path.amplitude_m, 0.0)))
    fi = float(path.frequency_hz[i])
    from piezobeam.mhb.simulate import orbit_start
    start = orbit_start(np.asarray(path.coefficients[i]).reshape(11, 2), omega=2 * np.pi * fi)
    rk4 = simulate(rom, point=0.37, frequency_hz=fi, voltage=30.0, harmonics=3, tol=1e-10, initial=start)
    assert rk4.success
    assert rk4.harmonics[1] == pytest.approx(path.harmonics_m[i][1], rel=1e-5)
    assert rk4.harmonics[3] == pytest.approx(path.harmonics_m[i][3], rel=1e-3)
    run = mhb.simulate(model, frequency_hz=fi, voltage=30.0, periods=3, initial=start, harmonics=3)
    assert run.harmonics_m[1] == pytest.approx(rk4.harmonics[1], rel=1e-4)


@pytest.fixture(scope="module")
def lossy_curves():
    from piezobeam.identify import synthesize
    from piezobeam.modal import exact_modes

    mat = replace(default_system().material("PIC151"), youngs_modulus_1=0.0, d31_1=0.0, d31_2=0.0,
                  youngs_modulus_2=-1e18, strain_damping_2=Z2)
    truth = default_system().with_convention("consistent").with_materials(mat)
    modal = exact_modes(truth, 2)
    f1 = modal.frequencies_hz[0]
    curves = [synthesize(truth, np.linspace(5, 100, 12), frequency_hz=f, point=0.37, noise=0.0, modal=modal)
              for f in (f1, 0.99 * f1)]
    return truth, modal, curves


def _check_loss_jacobian(truth, modal, curves):
    """The identification's analytic Jacobian with the loss parameters against central
    differences of its residual."""
    from piezobeam.identify.parameters import ParameterSpace
    from piezobeam.identify.problem import Problem
    from piezobeam.identify.statistics import central_jacobian

    problem = Problem.build(truth, curves, modal=modal)
    space = ParameterSpace.build(truth, "PIC151", ("youngs_modulus_2", "strain_damping_2", "rate_damping_3"),
                                 problem.strain_reference, modal.omega[0])
    x = space.x0 * np.array([1.1, 0.8, 1.0]) + np.array([0.0, 0.0, 0.05])
    J = problem.jacobian(space, x)
    fd = central_jacobian(problem.residual_function(space), x, *space.x_bounds, step=1e-7)
    assert np.abs(J[:, 1:]).max() > 0
    np.testing.assert_allclose(J, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())


def test_identify_jacobian_with_loss_parameters(lossy_curves):
    _check_loss_jacobian(*lossy_curves)


def test_identify_recovers_the_strain_damping_and_flags_the_pair(lossy_curves):
    from piezobeam.identify import fit

    truth, modal, curves = lossy_curves
    mat = truth.material("PIC151")
    start = truth.with_materials(replace(mat, youngs_modulus_2=-0.5e18, strain_damping_2=Z2 / 3))
    r = fit(start, curves, ("youngs_modulus_2", "strain_damping_2"), modal=modal, starts=2)
    assert r.success and set(r.identifiable) == {"youngs_modulus_2", "strain_damping_2"}
    assert r.values["youngs_modulus_2"] == pytest.approx(-1e18, rel=1e-6)
    assert r.values["strain_damping_2"] == pytest.approx(Z2, rel=1e-3)
    # near one resonance zeta_2 and zeta_3 act through one equivalent damping: only a
    # combination is determined
    pair = fit(start, curves, ("strain_damping_2", "rate_damping_3"), modal=modal, starts=2)
    assert set(pair.not_identifiable) == {"strain_damping_2", "rate_damping_3"}
    with pytest.raises(PiezobeamError, match="rate_damping_3"):
        fit(start, curves, ("rate_damping_3",), modal=modal, bounds={"rate_damping_3": (-1.0, 1.0)})


@pytest.fixture(scope="module")
def lossy_backbone():
    from piezobeam.identify import synthesize
    from piezobeam.modal import exact_modes

    mat = replace(default_system().material("PIC151"), youngs_modulus_1=0.0, d31_1=0.0, d31_2=0.0,
                  youngs_modulus_2=-1e18, strain_damping_2=3e11)
    truth = default_system().with_convention("consistent").with_materials(mat)
    modal = exact_modes(truth, 2)
    curve = synthesize(truth, np.linspace(10, 100, 8), point=0.37, noise=0.0, kind="backbone", mode=1,
                       modal=modal)
    return truth, modal, curve


def test_identify_backbone_jacobian_with_loss_parameters(lossy_backbone):
    """identify's backbone kind with non-linear damping: the top's two equations
    (piezobeam.hb.folds.top_sensitivity) give the Jacobian."""
    truth, modal, curve = lossy_backbone
    _check_loss_jacobian(truth, modal, [curve])


def test_identify_recovers_the_strain_damping_from_a_backbone(lossy_backbone):
    from piezobeam.identify import fit

    truth, modal, curve = lossy_backbone
    mat = truth.material("PIC151")
    start = truth.with_materials(replace(mat, youngs_modulus_2=-0.5e18, strain_damping_2=1e11))
    r = fit(start, [curve], ("youngs_modulus_2", "strain_damping_2"), modal=modal)
    assert r.success
    assert r.values["youngs_modulus_2"] == pytest.approx(-1e18, rel=1e-6)
    assert r.values["strain_damping_2"] == pytest.approx(3e11, rel=1e-3)


def test_polynomial_oscillator_model_refuses_what_it_cannot_represent():
    from piezobeam.mhb import oscillator_model

    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0, mu3=0.01)
    with pytest.raises(PiezobeamError, match="mu3 = 0.01.*ritz_model"):
        oscillator_model(osc)
    assert oscillator_model(replace(osc, mu3=0.0)).n == 1


def test_adapter_composes_with_a_base_force_that_depends_on_rates():
    """A base model with its own rate terms (as geometric inertia, rates = 2): the wrapper
    passes v and a through, adds its damping to the base's rate Jacobians and keeps the base's
    conservative part."""
    from piezobeam.rom.extended import ExtendedRitzModel

    rom = reduced_model(PAPER, modes=(0, 1))
    base = ritz_model(replace(rom, damping_displacement=None, damping_rate=None), point=0.37)
    N = np.random.default_rng(5).normal(size=(2, 2, 2, 2))
    reduced = rom

    class Geometric:  # q_i q_j a_l of an inertia-like term, conservative
        rates, n, degree, rom = 2, 2, 3, reduced

        def force(self, q, u, v, a):
            return base.force(q, u) + np.einsum("kijl,Ni,Nj,Nl->Nk", N, q, q, a)

        def force_jacobian(self, q, u, v, a):
            return base.force_jacobian(q, u) + (np.einsum("kcjl,Nj,Nl->Nkc", N, q, a)
                                                + np.einsum("kicl,Ni,Nl->Nkc", N, q, a)).reshape(len(q), 4)

        def force_rate_jacobian(self, q, u, v, a):
            return np.zeros((len(q), 4)), np.einsum("kijc,Ni,Nj->Nkc", N, q, q).reshape(len(q), 4)

        def conservative_force(self, q, u, v, a):
            return self.force(q, u, v, a)

    model = ExtendedRitzModel(Geometric())
    assert model.rates == 2
    rng = np.random.default_rng(6)
    q, v, a, u = (rng.normal(size=(3, 2)) * 1e-3, rng.normal(size=(3, 2)) * 0.1,
                  rng.normal(size=(3, 2)), rng.normal(size=3) * 30)
    h = 1e-30
    for arg, pos in (("q", 0), ("v", 2), ("a", 3)):
        args = [q, u, v, a]
        cols = []
        for l in range(2):
            shifted = list(args)
            shifted[pos] = args[pos] + 1j * h * np.eye(2)[l]
            cols.append(model.force(*shifted).imag / h)
        J = np.stack(cols, -1).reshape(3, 4)
        got = {"q": model.force_jacobian(q, u, v, a), "v": model.force_rate_jacobian(q, u, v, a)[0],
               "a": model.force_rate_jacobian(q, u, v, a)[1]}[arg]
        np.testing.assert_allclose(got, J, rtol=1e-9, atol=1e-14)
    damping = rom.damping_force(q, v)
    np.testing.assert_allclose(model.force(q, u, v, a) - model.conservative_force(q, u, v, a), damping, rtol=1e-10)


def test_amplitude_voltage_curve_with_nonlinear_damping_is_the_balance_inverted():
    """The explicit U0(A) of the amplitude-voltage curve (D -> d_eq(A) Omega) against the
    polynomial roots at those voltages, and the closed form at eps1 = g = 0 at resonance."""
    from piezobeam.hb import amplitude_vs_voltage

    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.05, f=1.0, g=0.1, mu2=0.3, mu3=0.2)
    w = 0.98
    res = amplitude_vs_voltage(osc, omega=w, voltages=np.linspace(0.001, 0.05, 8))
    A, U = np.asarray(res.curve_modal_amplitude), np.asarray(res.curve_voltage)
    ok = np.isfinite(U) & (U > 0.002) & (U < 0.05)
    pick = np.flatnonzero(ok)[:: max(1, ok.sum() // 6)]
    for a, u in zip(A[pick], U[pick]):
        roots = harmonic_balance(osc, omega=w, voltage=u).modal_amplitude.ravel()
        assert np.nanmin(np.abs(roots - a)) <= 1e-8 * a
    lin = replace(osc, eps1=0.0, g=0.0)
    res = amplitude_vs_voltage(lin, omega=1.0, voltages=[0.02])
    A0 = res.states.modal_amplitude.ravel()[0]
    # at Omega = omega_0 the balance is A d_eq(A) = f U0
    assert A0 * lin.damping_at(A0, omega=1.0) == pytest.approx(0.02, rel=1e-10)
