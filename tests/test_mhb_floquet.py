"""NLvib's Duffing example and a parametrically excited oscillator against time integration.

The references are computed here without the balance: periodic orbits by Newton shooting on
solve_ivp (DOP853), Floquet multipliers as eigenvalues of the monodromy matrix from the
variational equations integrated over one period.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.mhb import PolynomialModel, frequency_response

# NLvib example 1: mu q'' + zeta q' + kappa q + gamma q^3 = P cos(Omega t)
MU, ZETA, KAPPA, GAMMA, P = 1.0, 0.05, 1.0, 0.1, 0.18
BAND = (0.5 / (2 * math.pi), 1.6 / (2 * math.pi))


def duffing_rhs(omega, forcing=P, parametric=0.0, zeta=ZETA, gamma=GAMMA):
    """y = (q, v, Phi row-major); q'' = (P cos - zeta v - (kappa - e cos) q - gamma q^3) / mu."""
    def rhs(t, y):
        q, v = y[0], y[1]
        c = math.cos(omega * t)
        stiff = KAPPA - parametric * c
        acc = (forcing * c - zeta * v - stiff * q - gamma * q**3) / MU
        a = np.array([[0.0, 1.0], [-(stiff + 3 * gamma * q * q) / MU, -zeta / MU]])
        return np.concatenate([[v, acc], (a @ y[2:].reshape(2, 2)).ravel()])
    return rhs


def one_period(rhs, omega, state, samples=0):
    period = 2 * math.pi / omega
    t_eval = np.linspace(0, period, samples + 1) if samples else None
    sol = solve_ivp(rhs, (0, period), np.concatenate([state, np.eye(2).ravel()]), method="DOP853",
                    rtol=1e-12, atol=1e-14, t_eval=t_eval)
    return sol.y[:2, -1], sol.y[2:, -1].reshape(2, 2), sol.y[0, :-1]


def shoot(rhs, omega, state):
    """The periodic orbit through the neighbourhood of ``state`` (Newton on x(T) - x(0))."""
    for _ in range(12):
        end, monodromy, _ = one_period(rhs, omega, state)
        step = np.linalg.solve(monodromy - np.eye(2), -(end - state))
        state = state + step
        if np.max(np.abs(step)) < 1e-12:
            break
    return state


def initial_state(path, i):
    """(q(0), q'(0)) of path point i from its harmonic coefficients."""
    c = path.coefficients[i, :, 0]
    k = np.arange(1, path.harmonics + 1)
    omega = 2 * math.pi * path.frequency_hz[i]
    return np.array([c[0] + c[1::2].sum(), omega * (k * c[2::2]).sum()])


def harmonic_one(samples):
    return 2 * abs(np.fft.rfft(samples)[1]) / samples.size


@pytest.fixture(scope="module")
def nlvib():
    model = PolynomialModel([[MU]], [[ZETA]], [[KAPPA]], [(0, GAMMA, [3])], [(0, P, [0])])
    return frequency_response(model, voltage=1.0, band_hz=BAND, harmonics=7)


def test_nlvib_path_is_complete_with_two_folds(nlvib):
    assert nlvib.success and nlvib.ending.value == "completed"
    assert [b.kind for b in nlvib.bifurcations] == ["fold", "fold"]
    assert nlvib.frequency_hz[0] == BAND[0] and nlvib.frequency_hz[-1] == BAND[1]
    assert nlvib.harmonics_converged and nlvib.highest_share < 1e-5


def _checked_points(path):
    """Indices: one point below the band of folds, each of the three branches at Omega ~ 1.2, one above."""
    w = 2 * math.pi * path.frequency_hz
    near = np.flatnonzero(np.abs(w - 1.2) < 0.03)
    branches = [near[np.argmin(np.abs(path.amplitude_m[near] - a))] for a in (0.4, 1.5, 2.6)]
    return [int(np.argmin(np.abs(w - 0.8)))] + branches + [int(np.argmin(np.abs(w - 1.5)))]


@pytest.mark.slow
def test_balance_states_and_multipliers_match_shooting(nlvib):
    points = _checked_points(nlvib)
    assert len(set(points)) == 5
    stabilities = []
    for i in points:
        omega = 2 * math.pi * nlvib.frequency_hz[i]
        rhs = duffing_rhs(omega)
        state = shoot(rhs, omega, initial_state(nlvib, i))
        _, monodromy, q = one_period(rhs, omega, state, samples=16384)
        assert harmonic_one(q) == pytest.approx(nlvib.amplitude_m[i], rel=1e-8)
        assert np.max(np.abs(q)) == pytest.approx(nlvib.peak_m[i], rel=1e-6)  # sampling error < 1e-7
        reference = np.linalg.eigvals(monodromy)
        hill = nlvib.multipliers[i]
        for mu in reference:
            assert np.min(np.abs(hill - mu)) < 1e-7
        assert nlvib.stable[i] == (np.max(np.abs(reference)) < 1)
        stabilities.append(bool(nlvib.stable[i]))
    assert stabilities == [True, True, False, True, True]


def _fold_defects(path):
    """|mu - 1| of the monodromy matrix integrated from each located fold state."""
    defects = []
    for fold in path.bifurcations:
        omega = 2 * math.pi * fold.frequency_hz
        c = fold.coefficients[:, 0]
        k = np.arange(1, path.harmonics + 1)
        state = np.array([c[0] + c[1::2].sum(), omega * (k * c[2::2]).sum()])
        _, monodromy, _ = one_period(duffing_rhs(omega), omega, state)
        defects.append(np.min(np.abs(np.linalg.eigvals(monodromy) - 1)))
    return np.array(defects)


@pytest.mark.slow
def test_folds_have_a_unit_multiplier_converging_with_harmonics(nlvib):
    model = PolynomialModel([[MU]], [[ZETA]], [[KAPPA]], [(0, GAMMA, [3])], [(0, P, [0])])
    defects = [_fold_defects(frequency_response(model, voltage=1.0, band_hz=BAND, harmonics=H))
               for H in (5, 7, 9, 11)]
    defects[1] = _fold_defects(nlvib)
    top = np.array([d[0] for d in defects])      # the upper fold (A ~ 2.8), where the up-sweep drops
    assert np.all(top[1:] < top[:-1] / 20)       # spectral convergence in H
    assert top[-1] < 1e-8 and max(d[1] for d in defects) < 1e-6
    first = nlvib.bifurcations[0]
    assert first.amplitude_m == pytest.approx(nlvib.amplitude_m.max(), rel=1e-2)


@pytest.mark.slow
def test_parametric_resonance_is_a_period_doubling_of_the_rest_state():
    # q'' + 0.02 q' + q + 0.1 q^3 = 0.4 q cos(Omega t): the rest state loses stability in the
    # principal tongue of parametric resonance around Omega = 2 (Floquet multiplier -1)
    model = PolynomialModel([[1.0]], [[0.02]], [[1.0]], [(0, 0.1, [3])], [(0, 0.4, [1])])
    path = frequency_response(model, voltage=1.0, band_hz=(1.5 / (2 * math.pi), 2.5 / (2 * math.pi)),
                              harmonics=7)
    doublings = [b for b in path.bifurcations if b.kind == "period_doubling"]
    assert path.success and len(doublings) == 2
    for b in doublings:
        omega = 2 * math.pi * b.frequency_hz
        _, monodromy, _ = one_period(duffing_rhs(omega, forcing=0.0, parametric=0.4, zeta=0.02), omega,
                                     np.zeros(2))
        assert np.min(np.abs(np.linalg.eigvals(monodromy) + 1)) < 1e-6
    inside = (path.frequency_hz > doublings[0].frequency_hz) & (path.frequency_hz < doublings[1].frequency_hz)
    assert inside.any() and not path.stable[inside].any() and path.stable[~inside].all()
