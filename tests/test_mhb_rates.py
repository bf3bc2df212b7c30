"""Rate- and voltage-dependent forces in the balance, against time integration.

Three models of the extended protocol, written out by hand here:
- Duffing with cubic damping c3 q'^3 (rates = 1),
- Duffing with the inextensible-cantilever inertia beta (q^2 q'' + q q'^2) (rates = 2),
- Duffing under an electrostriction-like force -(u + c u^2) P (force_voltage).
References: periodic orbits by Newton shooting on solve_ivp (``periodic_orbit``, which knows
nothing of the balance), Floquet multipliers from their monodromy matrices, the energy
dissipated per cycle as the integral over the orbit, finite differences for derivatives.
"""

import math

import numpy as np
import pytest

from piezobeam.mhb import (
    Balance,
    PolynomialModel,
    backbone,
    frequency_response,
    orbit_start,
    periodic_orbit,
    simulate,
    voltage_response,
)
from piezobeam.mhb.hill import floquet_exponents, multipliers

ZETA, GAMMA, P = 0.05, 0.1, 0.18


class _OneCoordinate:
    """q'' + zeta q' + q + force = 0: the linear part shared by the models below."""

    n = 1
    mass, damping, stiffness = np.eye(1), ZETA * np.eye(1), np.eye(1)
    output = np.ones(1)
    pattern = (np.array([0]), np.array([0]))


class CubicDamping(_OneCoordinate):
    """q'' + zeta q' + q + gamma q^3 + c3 q'^3 = P u."""

    degree, rates = 3, 1

    def __init__(self, c3=0.003):
        self.c3 = c3

    def force(self, q, u, v, a):
        return GAMMA * q**3 + self.c3 * v**3 - P * u[:, None]

    def force_jacobian(self, q, u, v, a):
        return 3 * GAMMA * q**2

    def force_rate_jacobian(self, q, u, v, a):
        return 3 * self.c3 * v**2, None

    def conservative_force(self, q, u, v, a):
        return GAMMA * q**3 - P * u[:, None]


class CantileverInertia(_OneCoordinate):
    """q'' + zeta q' + q + gamma q^3 + beta (q^2 q'' + q q'^2) = P u (conservative inertia terms)."""

    degree, rates = 3, 2

    def __init__(self, beta=0.3):
        self.beta = beta

    def force(self, q, u, v, a):
        return GAMMA * q**3 + self.beta * (q**2 * a + q * v**2) - P * u[:, None]

    def force_jacobian(self, q, u, v, a):
        return 3 * GAMMA * q**2 + self.beta * (2 * q * a + v**2)

    def force_rate_jacobian(self, q, u, v, a):
        return 2 * self.beta * q * v, self.beta * q**2


class Electrostriction(_OneCoordinate):
    """q'' + zeta q' + q + gamma q^3 = (u + c u^2) P, u = U cos(Omega t)."""

    degree = 3

    def __init__(self, c=0.5):
        self.c = c

    def force(self, q, u):
        return GAMMA * q**3 - (u + self.c * u**2)[:, None] * P

    def force_jacobian(self, q, u):
        return 3 * GAMMA * q**2

    def force_voltage(self, q, u, v=None, a=None):
        return -(1 + 2 * self.c * u)[:, None] * P * np.ones_like(q)


def _fd_checks(model, x, omega, u, damped=True):
    b = Balance(model, 5)
    h = 1e-6
    jac = b.jacobian(x, omega=omega, voltage=u, damped=damped)
    eye = np.eye(b.size)
    fd = np.column_stack([(b.residual(x + h * e, omega=omega, voltage=u, damped=damped)
                           - b.residual(x - h * e, omega=omega, voltage=u, damped=damped))
                          / (2 * h) for e in eye])
    d_om = (b.residual(x, omega=omega + h, voltage=u, damped=damped)
            - b.residual(x, omega=omega - h, voltage=u, damped=damped)) / (2 * h)
    assert np.allclose(jac, fd, atol=1e-7)
    assert np.allclose(b.d_omega(x, omega=omega, damped=damped, voltage=u), d_om, atol=1e-7)
    if damped:
        d_u = (b.residual(x, omega=omega, voltage=u + h) - b.residual(x, omega=omega, voltage=u - h)) / (2 * h)
        assert np.allclose(b.d_voltage(x, omega=omega, voltage=u), d_u, atol=1e-7)


@pytest.mark.parametrize("model", [CubicDamping(), CantileverInertia(), Electrostriction()],
                         ids=["cubic-damping", "cantilever-inertia", "electrostriction"])
def test_jacobian_and_parameter_derivatives_match_differences(model):
    rng = np.random.default_rng(3)
    x = 0.4 * rng.standard_normal(11)
    _fd_checks(model, x, 1.1, 0.8)
    _fd_checks(model, x, 1.1, 0.0, damped=False)


def test_models_without_rates_are_called_as_before():
    """rates = 0 keeps force(q, u): the Duffing polynomial and its hand-written twin agree."""
    poly = PolynomialModel([[1.0]], [[ZETA]], [[1.0]], [(0, GAMMA, [3])], [(0, P, [0])])
    x = np.linspace(-0.3, 0.5, 11)
    es = Electrostriction(c=0.0)
    assert Balance(poly, 5).rates == Balance(es, 5).rates == 0
    assert np.allclose(Balance(poly, 5).residual(x, omega=1.2, voltage=0.7),
                       Balance(es, 5).residual(x, omega=1.2, voltage=0.7), atol=1e-15)


def _orbit_checks(model, path, indices, voltage):
    """Shooting from each balance state: harmonics and multipliers agree with the balance and Hill."""
    results = []
    for i in indices:
        omega = 2 * math.pi * path.frequency_hz[i]
        f = path.frequency_hz[i]
        state, mu = periodic_orbit(model, frequency_hz=f, voltage=voltage,
                                   state=orbit_start(path.coefficients[i], omega=omega))
        run = simulate(model, frequency_hz=f, voltage=voltage, periods=1, initial=state, samples_per_period=256,
                       harmonics=path.harmonics, rtol=1e-12, atol=1e-14)
        results.append((i, omega, state, mu, run))
        assert run.harmonics_m[1] == pytest.approx(path.amplitude_m[i], rel=1e-7)
        assert run.harmonics_m[3] == pytest.approx(path.harmonics_m[i, 3], rel=1e-4, abs=1e-9)
        hill = path.multipliers[i]
        for m in mu:
            assert np.min(np.abs(hill - m)) < 1e-6
        assert path.stable[i] == (np.max(np.abs(mu)) < 1)
    return results


def _three_branches(path):
    """One point on each of the three branches between the two folds (at their mid frequency)."""
    (lo, hi) = path.bifurcations
    omega = math.pi * (lo.frequency_hz + hi.frequency_hz)
    w = 2 * math.pi * path.frequency_hz
    cuts = [0, lo.index + 1, hi.index + 1, w.size]
    return [int(a + np.argmin(np.abs(w[a:b] - omega))) for a, b in zip(cuts[:-1], cuts[1:])]


@pytest.fixture(scope="module")
def cubic_damping_path():
    return frequency_response(CubicDamping(), voltage=1.0, band_hz=(0.5 / (2 * math.pi), 1.6 / (2 * math.pi)),
                              harmonics=7)


@pytest.mark.slow
def test_cubic_damping_amplitude_multipliers_and_energy_per_cycle(cubic_damping_path):
    model, path = CubicDamping(), cubic_damping_path
    assert path.success and [b.kind for b in path.bifurcations] == ["fold", "fold"]
    plain = frequency_response(PolynomialModel([[1.0]], [[ZETA]], [[1.0]], [(0, GAMMA, [3])], [(0, P, [0])]),
                               voltage=1.0, band_hz=(0.5 / (2 * math.pi), 1.6 / (2 * math.pi)), harmonics=7)
    assert path.amplitude_m.max() < 0.9 * plain.amplitude_m.max()      # the cubic damper limits the peak
    picks = _three_branches(path) + [int(np.argmin(np.abs(2 * math.pi * path.frequency_hz - 0.8)))]
    results = _orbit_checks(model, path, picks, 1.0)
    assert [bool(path.stable[i]) for i in picks] == [True, False, True, True]
    fine = np.linspace(0, 2 * np.pi, 64, endpoint=False)               # exact for degree 4 H = 28
    for i, omega, _state, _mu, run in results:
        c = path.coefficients[i, :, 0]
        k = np.arange(1, path.harmonics + 1)
        v = omega * (np.cos(np.outer(fine, k)) @ (k * c[2::2]) - np.sin(np.outer(fine, k)) @ (k * c[1::2]))
        period = 2 * np.pi / omega
        dissipated = period * np.mean(ZETA * v**2 + model.c3 * v**4)  # closed-form integral over the orbit
        work_in = math.pi * P * 1.0 * c[2]                             # integral of P U cos(Omega t) q'
        assert dissipated == pytest.approx(work_in, rel=1e-10)         # energy balance of the balance
        vt = run.v[:-1, 0]
        simulated = period * np.mean(ZETA * vt**2 + model.c3 * vt**4)
        assert simulated == pytest.approx(dissipated, rel=1e-7)


@pytest.mark.slow
def test_cantilever_inertia_balance_and_hill_against_shooting():
    model = CantileverInertia()
    path = frequency_response(model, voltage=0.5, band_hz=(0.4 / (2 * math.pi), 1.4 / (2 * math.pi)), harmonics=13)
    assert path.success and path.harmonics_converged
    assert [b.kind for b in path.bifurcations] == ["fold", "fold"]
    w_peak = 2 * math.pi * path.frequency_hz[np.argmax(path.amplitude_m)]
    assert w_peak < 1.0                   # the inertia term softens the response (beats gamma q^3 here)
    picks = _three_branches(path) + [int(np.argmin(np.abs(2 * math.pi * path.frequency_hz - 1.3)))]
    _orbit_checks(model, path, picks, 0.5)
    assert [bool(path.stable[i]) for i in picks] == [True, False, True, True]


def test_electrostriction_mean_and_second_harmonic_against_time_integration():
    model = Electrostriction()
    f = 0.7 / (2 * math.pi)
    path = voltage_response(model, frequency_hz=f, voltage_max=1.0, harmonics=6)
    assert path.success and path.voltage_v[-1] == pytest.approx(1.0)
    state, mu = periodic_orbit(model, frequency_hz=f, voltage=1.0,
                               state=orbit_start(path.coefficients[-1], omega=0.7))
    run = simulate(model, frequency_hz=f, voltage=1.0, periods=1, initial=state, samples_per_period=256,
                   harmonics=6, rtol=1e-12, atol=1e-14)
    # the mean and 2 Omega come from c u^2 = c U^2 (1 + cos 2 Omega t) / 2 (and gamma q^3)
    assert path.harmonics_m[-1, 0] > 0.03 and path.harmonics_m[-1, 2] > 0.01
    for k in (0, 1, 2, 3):
        assert run.harmonics_m[k] == pytest.approx(path.harmonics_m[-1, k], rel=1e-6, abs=1e-10)
    assert path.stable[-1] == (np.max(np.abs(mu)) < 1)
    # without the cubic term the mean is the static response to P c U^2 / 2: exact
    linear = Electrostriction()
    linear_path = voltage_response(_without_cubic(linear), frequency_hz=f, voltage_max=1.0, harmonics=3)
    assert linear_path.harmonics_m[-1, 0] == pytest.approx(P * 0.5 * 0.5, rel=1e-12)
    response = 1 / abs(complex(1 - 4 * 0.49, 2 * 0.7 * ZETA))
    assert linear_path.harmonics_m[-1, 2] == pytest.approx(P * 0.5 * 0.5 * response, rel=1e-12)


def _without_cubic(model):
    class Linear(Electrostriction):
        def force(self, q, u):
            return -(u + self.c * u**2)[:, None] * P * np.ones_like(q)

        def force_jacobian(self, q, u):
            return np.zeros_like(q)
    return Linear(model.c)


def test_hill_on_a_rate_dependent_model_matches_monodromy_at_rest():
    """The rest state of a model with q'^3 and q^2 q'' terms: exponents of M q'' + D q' + K q."""
    model = CantileverInertia()
    b = Balance(model, 4)
    x = np.zeros(b.size)
    lam = floquet_exponents(b, b.jacobian(x, omega=1.3, voltage=0.0), omega=1.3, x=x, voltage=0.0)
    _, matrix = _rest_monodromy(model, 1.3)
    assert np.allclose(np.sort_complex(multipliers(lam, omega=1.3)), np.sort_complex(np.linalg.eigvals(matrix)),
                       atol=1e-9)
    with pytest.raises(ValueError, match="x="):
        floquet_exponents(b, b.jacobian(x, omega=1.3, voltage=0.0), omega=1.3)


def _rest_monodromy(model, omega):
    from piezobeam.mhb import monodromy
    return monodromy(model, frequency_hz=omega / (2 * math.pi), voltage=0.0, state=np.zeros(2))


def test_backbone_uses_the_conservative_force():
    """The cubic damper drops out of the backbone: the Duffing backbone, exactly."""
    duffing = PolynomialModel([[1.0]], [[0.0]], [[1.0]], [(0, GAMMA, [3])])
    a = backbone(CubicDamping(c3=0.5), mode=0, harmonics=5, amplitude_max=2.0)
    ref = backbone(duffing, mode=0, harmonics=5, amplitude_max=2.0)
    assert a.success and ref.success
    w = np.interp(ref.amplitude_m, a.amplitude_m, a.frequency_hz)
    assert np.allclose(w, ref.frequency_hz, rtol=1e-6)


def test_simulate_linear_oscillator_closed_form_and_monodromy():
    lin = PolynomialModel([[2.0]], [[0.3]], [[5.0]], excitation=[(0, 1.0, [0])])
    omega = 1.4
    run = simulate(lin, frequency_hz=omega / (2 * math.pi), voltage=0.2, periods=60, monodromy=True,
                   samples_per_period=32, harmonics=3)
    expected = 0.2 / abs(5.0 - 2.0 * omega**2 + 0.3j * omega)
    assert run.success and run.harmonics_m[1] == pytest.approx(expected, rel=1e-8)
    assert run.harmonics_m[0] < 1e-10 and run.harmonics_m[2] < 1e-10
    s = np.roots([2.0, 0.3, 5.0])                       # exponents of the free oscillator
    assert np.allclose(np.sort_complex(run.multipliers), np.sort_complex(np.exp(s * 2 * math.pi / omega)),
                       atol=1e-9)


class _Sparse:
    """A model with its matrices as scipy.sparse (the FE adapters' form), same force."""

    def __init__(self, model):
        import scipy.sparse as sp
        self._m = model
        for name in ("n", "degree", "output", "pattern", "rates"):
            setattr(self, name, getattr(model, name))
        self.mass, self.damping, self.stiffness = (sp.csr_matrix(a) for a in
                                                   (model.mass, model.damping, model.stiffness))

    def __getattr__(self, name):
        return getattr(self._m, name)


@pytest.mark.parametrize("model", [CantileverInertia(), CubicDamping()], ids=["a-dependent", "v-dependent"])
def test_simulate_sparse_models_like_dense_ones(model):
    """Sparse matrices (sparse LU of M, and of M + df/da for the Newton on the acceleration)."""
    kw = dict(frequency_hz=0.9 / (2 * math.pi), voltage=0.5, periods=3, samples_per_period=32, harmonics=3,
              monodromy=True, initial=[0.3, -0.1])
    dense, sparse = simulate(model, **kw), simulate(_Sparse(model), **kw)
    assert dense.success and sparse.success
    assert np.allclose(sparse.q, dense.q, rtol=1e-9, atol=1e-12)
    assert np.allclose(sparse.multipliers, dense.multipliers, rtol=1e-8, atol=1e-12)
