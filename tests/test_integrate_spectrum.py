"""Harmonic content: symmetry forbids even harmonics; quadratic terms create them (section 7)."""

import numpy as np
import pytest

from piezobeam.integrate import simulate
from piezobeam.integrate.examples import single_mode
from piezobeam.rom import ReducedModel

F_HZ = 0.35 / (2 * np.pi)  # near a third of the resonance: a strong 3 Omega line
SETTLE = dict(tol=1e-13, periods=4000)


def relative(result):
    return result.harmonics / result.amplitude_m[..., None]


def coupled_cubic():
    """Two modes coupled only through a symmetric cubic tensor (a symmetric layout)."""
    k3 = np.zeros((2, 2, 2, 2))
    k3[0, 0, 0, 0], k3[1, 1, 1, 1] = 0.5, 0.8
    for idx in [(0, 0, 1, 1), (0, 1, 0, 1), (0, 1, 1, 0), (1, 0, 0, 1), (1, 0, 1, 0), (1, 1, 0, 0)]:
        k3[idx] = 0.2
    phi = np.array([1.0, -0.6])
    return ReducedModel(np.eye(2), np.diag([0.1, 0.15]), np.diag([1.0, 3.2]), np.array([1.0, 0.5]),
                        np.zeros((2, 2, 2)), k3, np.zeros((2, 2)), np.zeros((2, 2, 2)),
                        lambda x, derivative=0: np.repeat(phi[:, None], np.size(x), 1))


def test_symmetric_cubic_model_has_no_even_harmonics():
    r = simulate(single_mode(d=0.15, eps1=0.5), point=0.0, frequency_hz=F_HZ, voltage=[0.5, 1.0], **SETTLE)
    assert r.settled.all()
    rel = relative(r)
    assert np.all(rel[:, 0::2] < 1e-9)
    assert np.all(rel[:, 3] > 1e-3)


def test_coupled_cubic_modes_have_no_even_harmonics():
    r = simulate(coupled_cubic(), point=0.0, frequency_hz=F_HZ, voltage=1.0, **SETTLE)
    assert r.settled
    rel = relative(r)
    assert np.all(rel[0::2] < 1e-9) and rel[3] > 1e-3 and rel[5] > 1e-6


@pytest.mark.parametrize("terms", [dict(q=0.3), dict(h=0.3)])
def test_quadratic_terms_create_even_harmonics(terms):
    """K2 (from E_c^(1)) and G1 (gamma_1) break the symmetry (p, t) -> (-p, t + T/2)."""
    r = simulate(single_mode(d=0.15, eps1=0.5, **terms), point=0.0, frequency_hz=F_HZ, voltage=1.0, **SETTLE)
    assert r.settled
    rel = relative(r)
    assert rel[2] > 1e-3 and rel[0] > 1e-4 and rel[3] > 1e-3


def test_parametric_quadratic_term_keeps_the_symmetry():
    """G2 U p^2 (gamma_2, present in the symmetric layout) changes sign with U: odd harmonics only."""
    r = simulate(single_mode(d=0.15, eps1=0.5, g=0.3), point=0.0, frequency_hz=F_HZ, voltage=1.0, **SETTLE)
    assert r.settled
    rel = relative(r)
    assert np.all(rel[0::2] < 1e-9) and rel[3] > 1e-3


def test_quadratic_stiffness_second_harmonic_matches_perturbation_theory():
    """p'' + d p' + p + q p^2 = f cos(Omega t): the 2 Omega amplitude is q A^2 / (2 |1 - 4 Omega^2 + 2 i d Omega|)."""
    q, d, omega = 0.02, 0.15, 0.35
    r = simulate(single_mode(d=d, q=q), point=0.0, frequency_hz=omega / (2 * np.pi), voltage=1.0, **SETTLE)
    a = r.amplitude_m
    expected_2 = q * a**2 / (2 * abs(1 - 4 * omega**2 + 2j * d * omega))
    expected_0 = -q * a**2 / 2  # the mean: magnitude q A^2 / 2
    assert r.harmonics[2] == pytest.approx(expected_2, rel=0.05)
    assert r.harmonics[0] == pytest.approx(abs(expected_0), rel=0.05)


def test_spectrum_over_several_periods_equals_one_period():
    kw = dict(tol=1e-12, periods=4000)
    one = simulate(single_mode(d=0.15, eps1=0.5, q=0.3), point=0.0, frequency_hz=F_HZ, voltage=1.0, **kw)
    four = simulate(single_mode(d=0.15, eps1=0.5, q=0.3), point=0.0, frequency_hz=F_HZ, voltage=1.0,
                    spectrum_periods=4, **kw)
    assert four.periods_used == one.periods_used + 3
    np.testing.assert_allclose(four.harmonics, one.harmonics, rtol=1e-8, atol=1e-12 * one.amplitude_m)


def test_plot_draws_waveform_and_spectrum(tmp_path):
    r = simulate(single_mode(d=0.15, eps1=0.5, q=0.3), point=0.0, frequency_hz=[F_HZ, 2 * F_HZ], voltage=1.0)
    fig = r.plot_overview()
    assert len(fig.axes) == 3
    assert fig.axes[1].get_yscale() == "log"
    fig.savefig(tmp_path / "steady.png")
    assert len(r.run(0).plot_overview().axes) == 2
    # plot(ax=None) is one Axes: the amplitude curve over several runs, the waveform of one
    ax = r.plot()
    assert "frequency" in ax.get_xlabel() and ax.figure is not fig
    assert "t / T" in r.run(0).plot().get_xlabel()
