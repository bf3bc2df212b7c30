"""Harmonic balance of eq. (26): polynomial (31), linear limit, vectorisation, bad input."""

import numpy as np
import pytest
import sympy as sp

from piezobeam.errors import PiezobeamError
from piezobeam.hb import (
    SingleModeOscillator,
    balance_polynomial,
    balance_residual,
    harmonic_balance,
    paper_eq32_coefficients,
)
from piezobeam.rom import ReducedModel


def _derived_polynomial():
    """Eq. (31) from scratch: project eq. (26) on cos/sin(psi), psi = Omega t - phi, solve the
    two equations for (cos phi, sin phi) and impose cos^2 + sin^2 = 1."""
    A, W, U0, cphi, sphi, z = sp.symbols("A Omega U0 cphi sphi z")
    m, d, c, e, f, g, q, h = sp.symbols("m d c eps1 f g q h")
    cos_psi, sin_psi = (z + 1 / z) / 2, (z - 1 / z) / (2 * sp.I)
    p = A * cos_psi
    dp = -A * W * sin_psi
    ddp = -A * W**2 * cos_psi
    u = U0 * (cos_psi * cphi - sin_psi * sphi)  # cos(Omega t) = cos(psi + phi)
    residual = m * ddp + d * dp + c * p + q * p**2 + e * p**3 - (f + h * p + g * p**2) * u

    def mean(expr):  # average over a period = coefficient of z^0
        return sp.expand(expr * z**8).coeff(z, 8)

    eq_c = sp.expand(2 * mean(residual * cos_psi))
    eq_s = sp.expand(2 * mean(residual * sin_psi))
    sol = sp.solve([eq_c, eq_s], [cphi, sphi], dict=True)[0]
    X = sp.Symbol("X", positive=True)
    num = sp.numer(sp.together(sol[cphi] ** 2 + sol[sphi] ** 2 - 1))
    poly = sp.Poly(sp.expand(num.subs(A, sp.sqrt(X))), X)
    return poly, (W, U0, m, d, c, e, f, g, q, h), (eq_c, eq_s)


def test_sympy_rederivation_matches_code_coefficients():
    poly, symbols, (eq_c, eq_s) = _derived_polynomial()
    W, U0, m, d, c, e, f, g, q, h = symbols
    assert not ({q, h} & (eq_c.free_symbols | eq_s.free_symbols))  # no first-harmonic part
    assert poly.degree() == 5
    lam = sp.lambdify(symbols, [poly.coeff_monomial(poly.gens[0] ** i) for i in range(6)])
    rng = np.random.default_rng(7)
    for _ in range(20):
        vals = dict(omega=rng.uniform(0.3, 2), voltage=rng.uniform(0.1, 3))
        osc = SingleModeOscillator(m=rng.uniform(0.5, 2), d=rng.uniform(0.01, 0.5), c=rng.uniform(0.5, 3),
                                   eps1=rng.normal(), f=rng.normal(), g=rng.normal(), q=rng.normal(),
                                   h=rng.normal())
        ref = np.array(lam(vals["omega"], vals["voltage"], osc.m, osc.d, osc.c, osc.eps1, osc.f, osc.g,
                           osc.q, osc.h), float)
        ours = balance_polynomial(osc, omega=vals["omega"], voltage=vals["voltage"])
        ratio = ref[0] / ours[0]
        np.testing.assert_allclose(ref, ratio * ours, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def test_paper_eq32_differs_only_in_a1_and_a3():
    osc = SingleModeOscillator(m=1.0, d=0.05, c=1.0, eps1=-0.3, f=0.7, g=0.4)
    ours = balance_polynomial(osc, omega=0.9, voltage=2.0)
    paper = paper_eq32_coefficients(osc, omega=0.9, voltage=2.0)
    same = [0, 2, 4, 5]
    np.testing.assert_allclose(paper[same], ours[same], rtol=1e-13)
    assert abs(paper[1] - ours[1]) > 0.05 * abs(ours[1])
    assert abs(paper[3] - ours[3]) > 0.05 * abs(ours[3])
    # Without the parametric term the printed coefficients are right.
    duffing = SingleModeOscillator(m=1.0, d=0.05, c=1.0, eps1=-0.3, f=0.7)
    np.testing.assert_allclose(paper_eq32_coefficients(duffing, omega=0.9, voltage=2.0),
                               balance_polynomial(duffing, omega=0.9, voltage=2.0), rtol=1e-13)


def test_linear_limit_is_exact():
    osc = SingleModeOscillator(m=2.0, d=0.3, c=5.0, eps1=0.0, f=-1.5, g=0.0, q=0.7, h=0.4)
    omega = np.linspace(0.0, 4.0, 101)[:, None]
    voltage = np.array([0.5, 1.0, 10.0])
    r = harmonic_balance(osc, omega=omega, voltage=voltage)
    assert r.modal_amplitude.shape == (101, 3, 5) and np.all(r.count == 1) and r.success
    np.testing.assert_allclose(r.modal_amplitude[..., 0], osc.linear_amplitude(omega=omega, voltage=voltage),
                               rtol=1e-13)
    # p = A cos(Omega t - phi) with f U0 < 0: phase lag of the linear receptance plus pi
    lag = np.arctan2(osc.d * omega, osc.c - osc.m * omega**2) * np.ones_like(voltage)
    np.testing.assert_allclose(np.cos(r.phase[..., 0] - lag), -1.0, atol=1e-12)
    assert np.all(r.stable[..., 0]) and not r.stable[..., 1:].any()


def test_every_root_satisfies_both_balance_equations():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0, g=0.2)
    r = harmonic_balance(osc, omega=np.linspace(0.8, 1.4, 301), voltage=0.05)
    A, phi = r.modal_amplitude, r.phase
    res = balance_residual(osc, omega=r.omega[:, None], voltage=0.05, a=A * np.cos(phi), b=A * np.sin(phi))
    ok = np.isfinite(A)
    assert r.count.max() == 3
    assert np.nanmax(np.abs(res[ok])) < 1e-10
    assert np.all(np.diff(A, axis=-1)[np.isfinite(np.diff(A, axis=-1))] >= 0)  # ascending
    assert not r.stable[~ok].any() and np.all(np.isnan(phi[~ok]))


def _pointwise(osc, omega, voltage):
    """Independent reference: np.roots on each polynomial, kept if the balance holds."""
    coeffs = balance_polynomial(osc, omega=omega, voltage=voltage)
    roots = np.roots(np.trim_zeros(coeffs[::-1], "f"))
    X = np.sort(roots[(np.abs(roots.imag) < 1e-7 * np.abs(roots)) & (roots.real > 0)].real)
    return np.sqrt(X)


def test_vectorised_equals_pointwise():
    rng = np.random.default_rng(3)
    osc = SingleModeOscillator(m=1.0, d=0.03, c=1.0, eps1=-0.2, f=1.0, g=0.3)
    omega = rng.uniform(0.5, 1.5, 40)
    voltage = rng.uniform(0.0, 0.2, 7)
    grid = harmonic_balance(osc, omega=omega[:, None], voltage=voltage[None, :])
    for i, w in enumerate(omega):
        for j, u in enumerate(voltage):
            single = harmonic_balance(osc, omega=w, voltage=u)
            np.testing.assert_array_equal(grid.modal_amplitude[i, j], single.modal_amplitude)
            np.testing.assert_array_equal(grid.stable[i, j], single.stable)
            ref = _pointwise(osc, w, u)
            A = single.modal_amplitude[np.isfinite(single.modal_amplitude)]
            np.testing.assert_allclose(A, ref, rtol=1e-8)


def test_unforced_mode_reports_the_trivial_state():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    r = harmonic_balance(osc, omega=1.0, voltage=0.0)
    assert r.count == 1 and r.modal_amplitude[0] == 0.0 and r.stable[0]


def test_runaway_is_reported_not_hidden():
    # eps1 = 0 with a parametric term that outgrows the restoring force: no bounded state
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.0, f=1.0, g=1.0)
    r = harmonic_balance(osc, omega=[0.5, 1.0], voltage=5.0)
    assert not r.success and "no bounded" in r.message and np.any(r.count == 0)


@pytest.mark.parametrize("omega, voltage", [(-1.0, 1.0), (1.0, -1.0), (np.nan, 1.0), (1.0, np.inf),
                                            ("abc", 1.0), (1.0, [1.0, "x"])])
def test_bad_excitation_raises(omega, voltage):
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    with pytest.raises(PiezobeamError):
        harmonic_balance(osc, omega=omega, voltage=voltage)


def test_positional_frequency_is_refused():
    # the trap of the issue: 15.58 read as rad/s where Hz was meant; now one clear error
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    with pytest.raises(PiezobeamError, match=r"omega= \(rad/s\) or frequency_hz= \(Hz\)"):
        harmonic_balance(osc, 15.58, 100)
    with pytest.raises(PiezobeamError, match="not both"):
        harmonic_balance(osc, omega=1.0, frequency_hz=1.0, voltage=0.1)
    with pytest.raises(PiezobeamError, match="missing"):
        harmonic_balance(osc, voltage=0.1)


def test_frequency_in_hz_is_omega_over_two_pi():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    by_omega = harmonic_balance(osc, omega=1.1, voltage=0.05)
    by_hz = harmonic_balance(osc, frequency_hz=1.1 / (2 * np.pi), voltage=0.05)
    np.testing.assert_allclose(by_hz.modal_amplitude, by_omega.modal_amplitude, rtol=1e-12)
    np.testing.assert_allclose(by_hz.omega, 1.1, rtol=1e-15)


@pytest.mark.parametrize("kwargs", [dict(m=0.0), dict(c=-1.0), dict(d=-0.1), dict(eps1=np.nan),
                                    dict(f="big")])
def test_bad_oscillator_raises(kwargs):
    base = dict(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    with pytest.raises(PiezobeamError):
        SingleModeOscillator(**(base | kwargs))


def _model(n=2):
    rng = np.random.default_rng(0)
    return ReducedModel(
        mass=np.eye(n), damping=0.01 * np.eye(n), stiffness=np.diag([1.0, 9.0][:n]),
        forcing=rng.normal(size=n), quadratic=rng.normal(size=(n,) * 3), cubic=rng.normal(size=(n,) * 4),
        parametric_linear=rng.normal(size=(n, n)), parametric_quadratic=rng.normal(size=(n,) * 3),
        shape_values=lambda x, derivative=0: np.ones((n, np.size(x))))


def test_from_model_takes_the_diagonal_coefficients():
    rom = _model()
    osc = SingleModeOscillator.from_model(rom, mode=1)
    assert (osc.m, osc.d, osc.c) == (1.0, 0.01, 9.0)
    assert osc.eps1 == rom.cubic[1, 1, 1, 1] and osc.f == rom.forcing[1]
    assert osc.g == rom.parametric_quadratic[1, 1, 1] and osc.q == rom.quadratic[1, 1, 1]
    assert osc.h == rom.parametric_linear[1, 1]
    with pytest.raises(PiezobeamError):
        SingleModeOscillator.from_model(rom, mode=2)


def test_curve_function_is_the_expanded_polynomial_31():
    """F(w, X) of hb.balance.curve_function (product form) equals sum_i a_i X^i of
    balance_polynomial (the expanded coefficients) at w = Omega^2, and vanishes on every
    steady state harmonic_balance finds."""
    from piezobeam.hb.balance import curve_function

    osc = SingleModeOscillator(m=1.3, d=0.05, c=2.0, eps1=-0.4, f=0.7, g=0.9)
    omega, voltage = np.array([0.9, 1.2, 1.5]), np.array([0.1, 0.3, 0.05])
    X = np.array([0.02, 0.5, 3.0])
    poly = np.polynomial.polynomial.polyval
    expanded = np.array([poly(x, c) for x, c in zip(X, balance_polynomial(osc, omega=omega, voltage=voltage))])
    np.testing.assert_allclose(curve_function(osc, voltage, X, omega_squared=omega**2), expanded, rtol=1e-12)
    states = harmonic_balance(osc, omega=omega, voltage=voltage)
    for i in range(omega.size):
        for a in states.modal_amplitude[i][np.isfinite(states.modal_amplitude[i])]:
            # against its constant term a_0 = -(f U0)^4
            assert (abs(curve_function(osc, voltage[i], a * a, omega_squared=omega[i] ** 2))
                    <= 1e-9 * (osc.f * voltage[i]) ** 4)
