"""The rod's linear model against references: closed-form modes, the IEEE coupling relations,
the closed-form admittance of a free bar, and a finite-element check of the non-uniform field."""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from piezobeam.rod import admittance, ieee_k31, ieee_k33, preset, rod_modes, rod_ritz


@pytest.fixture(scope="module")
def rod():
    return preset("pic181-rod")


def _mechanical(rod, **kw):
    """The same rod with side electrodes: no non-local coupling, plain elastic modes."""
    return dataclasses.replace(rod, electrodes="sides", **kw)


@pytest.mark.parametrize("left,right,expected", [
    ("free", "free", lambda n: n * np.pi),
    ("fixed", "free", lambda n: (2 * n - 1) * np.pi / 2),
    ("free", "fixed", lambda n: (2 * n - 1) * np.pi / 2),
    ("fixed", "fixed", lambda n: n * np.pi),
])
def test_closed_form_modes(rod, left, right, expected):
    modes = rod_modes(_mechanical(rod, left=left, right=right), n=5)
    np.testing.assert_allclose(modes.lam, expected(np.arange(1, 6)), rtol=1e-12)


@pytest.mark.parametrize("ratio", [0.2, 1.0, 5.0])
def test_mass_loaded_transcendental(rod, ratio):
    """Fixed at 0, a mass m_tip at L: beta tan beta = m_rod / m_tip."""
    r = _mechanical(rod, left="fixed", right="mass", right_mass=rod.mass / ratio)
    modes = rod_modes(r, n=3)
    def f(b):
        return b * np.tan(b) - ratio
    ref = [brentq(f, k * np.pi + 1e-12, k * np.pi + np.pi / 2 - 1e-12) for k in range(3)]
    np.testing.assert_allclose(modes.lam, ref, rtol=1e-11)


def test_ritz_stiffness_is_diagonal_and_exact(rod):
    """Quadrature of the law on the exact modes gives K = diag(omega^2): modes orthogonal, exact."""
    for r in (rod, dataclasses.replace(rod, left="mass", left_mass=rod.mass, right="fixed")):
        model = rod_ritz(r, n=4)
        omega2 = (2 * np.pi * model.modes.frequency_hz) ** 2
        np.testing.assert_allclose(model.stiffness, np.diag(omega2), atol=1e-9 * omega2.max())


def test_ieee_k33_from_fr_fa(rod):
    """End electrodes: fr, fa of the model give the material's k33 by the IEEE formula; the
    anti-resonance converges to c^D's bar frequency as the modes are added (rate ~ n^-3)."""
    fa_exact = 1 / (2 * rod.length * np.sqrt(rod.density * rod.compliance_E * (1 - rod.coupling**2)))
    errors = []
    for n in (6, 12, 24):
        a = admittance(rod, modes=n)
        errors.append(abs(a.antiresonance_hz - fa_exact) / fa_exact)
    assert abs(a.coupling_ieee - rod.coupling) < 2e-6
    assert np.log2(errors[0] / errors[2]) / 2 > 2.8
    # the resonance itself is exact: x cot x = k33^2 with x = (pi/2) fr/fa
    x = np.pi / 2 * a.resonance_hz / fa_exact
    assert abs(x / np.tan(x) - rod.coupling**2) < 1e-10
    assert abs(ieee_k33(a.resonance_hz, fa_exact) - rod.coupling) < 1e-10


def test_ieee_k31_side_electrodes(rod):
    r = _mechanical(rod)
    a = admittance(r, modes=24)
    fr_exact = 1 / (2 * r.length * np.sqrt(r.density * r.compliance_E))
    assert abs(a.resonance_hz - fr_exact) / fr_exact < 1e-12
    assert abs(ieee_k31(a.resonance_hz, a.antiresonance_hz) - r.coupling) < 2e-6


def test_admittance_closed_form_free_bar(rod):
    """Free-free 33 bar: Y = i omega C0 / (1 - k^2 tan(x)/x), x = omega L / (2 v^D)."""
    r = dataclasses.replace(rod, material=dataclasses.replace(rod.material, quality_factor=1e12))
    a = admittance(r, band_hz=(20e3, 95e3), points=50, modes=40)
    vD = 1 / np.sqrt(r.density * r.compliance_E * (1 - r.coupling**2))
    x = 2 * np.pi * a.frequency_hz * r.length / (2 * vD)
    Y = 1j * 2 * np.pi * a.frequency_hz * r.capacitance_clamped / (1 - r.coupling**2 * np.tan(x) / x)
    np.testing.assert_allclose(a.admittance_s, Y, rtol=1e-4)


def _fe_eigenfrequencies(rod, elements):
    """Linear finite elements of the electromechanical rod: u and the element fields E_e as
    unknowns, Gauss's law (uniform D) and sum E_e h = 0 (short circuit) enforced exactly by
    a Lagrange multiplier; the field is eliminated at element level (condensation)."""
    h = rod.length / elements
    c, e, nu0, A = 1 / rod.compliance_E, rod.d / rod.compliance_E, rod.permittivity_S, rod.area
    n_u = elements + 1
    # unknowns: nodal u (n_u), element fields E (elements), multiplier D (1)
    N = n_u + elements + 1
    Kfull = np.zeros((N, N))
    for i in range(elements):
        Bu = np.zeros(N)
        Bu[i], Bu[i + 1] = -1 / h, 1 / h
        Ei = np.zeros(N)
        Ei[n_u + i] = 1.0
        # enthalpy per element: A h (c S^2/2 - e S E - nu0 E^2/2) + D-constraint h E
        Kfull += A * h * (c * np.outer(Bu, Bu) - e * (np.outer(Bu, Ei) + np.outer(Ei, Bu))
                          - nu0 * np.outer(Ei, Ei))
        Kfull[N - 1, n_u + i] += A * h
        Kfull[n_u + i, N - 1] += A * h
    mech, rest = np.arange(n_u), np.arange(n_u, N)
    Kuu, Kur, Krr = Kfull[np.ix_(mech, mech)], Kfull[np.ix_(mech, rest)], Kfull[np.ix_(rest, rest)]
    K = Kuu - Kur @ np.linalg.solve(Krr, Kur.T)
    M = np.zeros((n_u, n_u))
    for i in range(elements):
        M[i:i + 2, i:i + 2] += rod.density * A * h / 6 * np.array([[2, 1], [1, 2]])
    w2 = eigh(K, M, eigvals_only=True)
    return np.sqrt(np.abs(w2[w2 > 1e-6 * w2.max()][:3])) / (2 * np.pi)


def test_nonuniform_field_against_finite_elements(rod):
    """Free-free 33 rod, short circuit: the field E(x) = (D - e S)/nu0 is non-uniform; an FE
    model with element fields converges to the exact modes at O(h^2)."""
    exact = rod_modes(rod, n=3).frequency_hz
    errs = [np.abs(_fe_eigenfrequencies(rod, m) - exact) / exact for m in (40, 80)]
    assert np.all(errs[1] < 1e-3)      # linear elements: about (lambda h)^2 / 24
    rate = np.log2(errs[0] / errs[1])
    assert np.all((rate > 1.9) & (rate < 2.1))


@pytest.mark.parametrize("left,right,lam", [("free", "free", lambda n: n * np.pi),
                                            ("fixed", "free", lambda n: (2 * n - 1) * np.pi / 2)])
def test_rayleigh_love_dispersion(rod, left, right, lam):
    """Lateral inertia: free ends keep u' = 0, so beta L is unchanged and
    omega^2 = c beta^2 / (rho (1 + (nu r beta)^2)) (Love's dispersion relation)."""
    m = dataclasses.replace(rod.material, poisson_ratio=0.34)
    r = dataclasses.replace(rod, material=m, electrodes="sides", left=left, right=right, lateral_inertia=True)
    modes = rod_modes(r, n=3)
    beta = lam(np.arange(1, 4)) / r.length
    omega = beta * np.sqrt(1 / (r.compliance_E * r.density * (1 + r.love_length_squared * beta**2)))
    np.testing.assert_allclose(modes.lam, beta * r.length, rtol=1e-11)
    np.testing.assert_allclose(2 * np.pi * modes.frequency_hz, omega, rtol=1e-11)
    model = rod_ritz(r, n=3)
    np.testing.assert_allclose(model.stiffness, np.diag(omega**2), atol=1e-9 * omega.max() ** 2)
