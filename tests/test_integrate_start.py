"""Starting on the single-harmonic steady state reaches the same periodic state sooner."""

import numpy as np

from piezobeam.integrate import harmonic_balance_start, simulate
from piezobeam.integrate.examples import single_mode
from piezobeam.rom import reduced_model
from piezobeam.system import default_system


def test_same_steady_state_in_fewer_periods():
    model = reduced_model(default_system(), modes=range(3))
    f, U = 15.5, np.array([5.0, 40.0, 90.0])
    rest = simulate(model, point=0.37, frequency_hz=f, voltage=U, tol=1e-8)
    hb = simulate(model, point=0.37, frequency_hz=f, voltage=U, tol=1e-8,
                  initial=harmonic_balance_start(model, frequency_hz=f, voltage=U))
    assert rest.settled.all() and hb.settled.all()
    np.testing.assert_allclose(hb.amplitude_m, rest.amplitude_m, rtol=1e-5)
    assert np.all(hb.periods_used < rest.periods_used)


def test_start_is_the_harmonic_balance_state_for_one_mode():
    """For a one-mode model the start is the HB solution: only higher harmonics are left to settle."""
    from piezobeam.hb import SingleModeOscillator, harmonic_balance

    model = single_mode(d=0.02, eps1=0.1)
    f, U = 0.16, 0.3
    y = harmonic_balance_start(model, frequency_hz=f, voltage=U)
    states = harmonic_balance(SingleModeOscillator.from_model(model), omega=2 * np.pi * f, voltage=U)
    assert np.isclose(np.hypot(y[0], y[1] / (2 * np.pi * f)), np.nanmin(states.modal_amplitude[states.stable]))
