"""Time integration of the paper's set-up: agreement with harmonic balance, modes, asymmetry."""

import numpy as np
import pytest

from piezobeam.integrate import simulate
from piezobeam.rom import reduced_model
from piezobeam.system import default_system, load

X = 0.37


@pytest.fixture(scope="module")
def paper_four():
    return reduced_model(default_system(), modes=range(4))


def test_one_mode_agrees_with_harmonic_balance(paper_four):
    """Section 4.3: 'eq. (26) was also solved by numerical integration, and good agreement was found'."""
    from piezobeam.hb import SingleModeOscillator, harmonic_balance

    one = paper_four.restrict([0])
    f_hz, volts = 15.45, np.array([10.0, 50.0, 100.0])
    phi = one.shape_values(np.array([X]))[0, 0]
    hb = harmonic_balance(SingleModeOscillator.from_model(one), omega=2 * np.pi * f_hz, voltage=volts,
                          shape_at_point=phi)
    assert np.all(hb.count == 1)
    r = simulate(one, point=X, frequency_hz=f_hz, voltage=volts)
    assert r.settled.all()
    # the 3 Omega harmonic the single-harmonic balance leaves out is ~1e-5 of the fundamental here;
    # the rest is the settling tolerance
    np.testing.assert_allclose(r.amplitude_m, hb.amplitude_at_point[:, 0], rtol=2e-5)


def test_four_coupled_modes_agree_with_one_near_the_first_resonance(paper_four):
    """Section 5: up to four fully coupled shape functions change the first-resonance response little."""
    volts = np.array([10.0, 100.0])
    one = simulate(paper_four.restrict([0]), point=X, frequency_hz=15.5775, voltage=volts)
    four = simulate(paper_four, point=X, frequency_hz=15.5775, voltage=volts)
    assert one.settled.all() and four.settled.all()
    np.testing.assert_allclose(four.amplitude_m, one.amplitude_m, rtol=0.01)
    assert np.all(np.isfinite(four.peak_strain)) and np.all(four.peak_strain > 0)


def test_shifted_patches_show_even_harmonics():
    """Section 7: patches shifted against each other make E1 and gamma1 act, so 2 Omega appears."""
    sym = simulate(reduced_model(default_system(), modes=(0,)), point=X, frequency_hz=15.5, voltage=50.0, tol=1e-9)
    shifted = simulate(reduced_model(load("examples/shifted.toml"), modes=(0,)), point=X, frequency_hz=15.5,
                       voltage=50.0, tol=1e-9)
    assert sym.harmonics[2] < 1e-6 * sym.amplitude_m
    assert shifted.harmonics[2] > 1e3 * sym.harmonics[2]
