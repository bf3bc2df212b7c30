"""Products of the harmonic balance: amplitude vs voltage, frequency response, backbone, plots."""

import matplotlib
import numpy as np
import pytest

from piezobeam.hb import (
    SingleModeOscillator,
    amplitude_vs_voltage,
    backbone,
    balance_residual,
    frequency_response,
    harmonic_balance,
    phase_of,
)

SOFT = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0, g=0.05)


def test_amplitude_vs_voltage_has_the_linear_prediction_beside_it():
    omega = 0.97
    r = amplitude_vs_voltage(SOFT, omega=omega, voltages=np.linspace(0, 0.03, 31), shape_at_point=-2.0,
                             strain_per_unit_p=1e-4)
    lin = abs(SOFT.f) * r.voltage / np.hypot(SOFT.c - SOFT.m * omega**2, SOFT.d * omega)
    np.testing.assert_allclose(r.linear_modal_amplitude, lin, rtol=1e-14)
    np.testing.assert_allclose(r.amplitude_at_point, 2.0 * r.states.modal_amplitude)  # |Phi(x)| A
    np.testing.assert_allclose(r.peak_strain, 1e-4 * r.states.modal_amplitude)
    assert np.array_equal(r.extrapolated, r.peak_strain > 1e-4)
    # weak drive: linear; strong drive: far from it
    assert abs(r.states.modal_amplitude[1, 0] / lin[1] - 1) < 1e-3
    assert abs(np.nanmax(r.states.modal_amplitude[-1]) / lin[-1] - 1) > 0.5


def test_frequency_response_curve_solves_the_balance_and_matches_the_grid():
    frf = frequency_response(SOFT, voltage=0.02, omega_band=(0.8, 1.1), points=300, strain_per_unit_p=2e-4,
                             strain_limit=1e-4)
    A = frf.curve_modal_amplitude
    for side in (0, 1):
        w = frf.curve_omega[side]
        ok = np.isfinite(w)
        phi = phase_of(SOFT, omega=w[ok], voltage=0.02, amplitude=A[ok])
        res = balance_residual(SOFT, omega=w[ok], voltage=0.02, a=A[ok] * np.cos(phi), b=A[ok] * np.sin(phi))
        assert np.abs(res).max() < 1e-9 * 0.02
    # every grid state lies on the curve, with the same stability
    st = frf.states
    for i in range(0, 300, 7):
        for A_i, s_i in zip(st.modal_amplitude[i][: st.count[i]], st.stable[i][: st.count[i]]):
            w = frf.curve_omega.ravel()
            j = np.nanargmin(np.abs(w - st.omega[i]) / st.omega[i] + np.abs(np.tile(A, 2) - A_i) / A_i)
            assert abs(w[j] / st.omega[i] - 1) < 2e-3
            assert frf.curve_stable.ravel()[j] == s_i
    assert [j.direction for j in frf.jumps] == ["down", "up"]
    assert frf.extrapolated.any() and not frf.extrapolated[0].any()


def test_frequency_response_accepts_a_grid():
    grid = np.linspace(0.9, 1.0, 11)
    frf = frequency_response(SOFT, voltage=0.01, omega_band=grid)
    np.testing.assert_array_equal(frf.omega, grid)
    np.testing.assert_allclose(frf.frequency_hz, grid / (2 * np.pi))


def test_frequency_response_without_any_steady_state():
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.0, f=1.0, g=1.0)
    frf = frequency_response(osc, voltage=5.0, omega_band=(0.5, 0.6), points=5)
    assert not frf.states.success and frf.jumps == () and frf.curve_modal_amplitude.size == 0


def test_backbone_softens_with_voltage():
    b = backbone(SOFT, voltages=np.linspace(0.002, 0.02, 6), omega_band=(0.8, 1.2), strain_per_unit_p=1e-4)
    assert np.all(np.diff(b.peak_omega) < 0) and np.all(np.diff(b.peak_modal_amplitude) > 0)
    # every peak is a steady state
    for u, A, w in zip(b.voltage, b.peak_modal_amplitude, b.peak_omega):
        r = harmonic_balance(SOFT, omega=w, voltage=u)
        assert np.nanmin(np.abs(r.modal_amplitude - A)) < 1e-6 * A
    np.testing.assert_allclose(b.peak_strain, 1e-4 * b.peak_modal_amplitude)


@pytest.mark.parametrize("make", [
    lambda: amplitude_vs_voltage(SOFT, omega=0.97, voltages=np.linspace(0, 0.03, 31), strain_per_unit_p=1e-4),
    lambda: frequency_response(SOFT, voltage=0.02, omega_band=(0.8, 1.1), strain_per_unit_p=1e-4),
    lambda: backbone(SOFT, voltages=np.linspace(0.002, 0.02, 6), omega_band=(0.8, 1.2), strain_per_unit_p=1e-4),
])
def test_plots_return_axes_and_mark_the_extrapolated_region(make):
    import matplotlib.pyplot as plt

    ax = make().plot()
    assert isinstance(ax, matplotlib.axes.Axes)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("extrapolated" in t for t in labels)
    fig, ax2 = plt.subplots()
    assert make().plot(ax2) is ax2
    plt.close("all")


@pytest.mark.parametrize("voltage", [2e4, 3e4])
def test_frequency_response_far_beyond_the_material_range_stays_finite(voltage):
    """At 2e4-3e4 V the fold function's 1/Q^2 pole and a side ending inside a bracket used to
    hand brentq NaN; the answer is finite, each jump starts on the response curve and is a
    jump (the point where P = 0, where the two sides touch and swap, is no fold)."""
    from piezobeam.errors import PiezobeamError
    from piezobeam.hb import mode_oscillator
    from piezobeam.hb.balance import curve_function
    from piezobeam.hb.folds import coupling_zero
    from piezobeam.system import default_system

    mo = mode_oscillator(default_system(), 0)
    osc, w0 = mo.oscillator, mo.natural_omega
    assert np.isfinite(coupling_zero(osc))  # the case this test is about
    try:
        frf = frequency_response(osc, voltage=voltage, omega_band=(0.5 * w0, 1.5 * w0))
    except PiezobeamError:
        return  # a clear error is an accepted answer; a ValueError is not
    assert np.isfinite(np.nanmax(frf.states.modal_amplitude))
    for jump in frf.jumps:
        X, w = jump.from_modal_amplitude**2, jump.omega**2
        # F(w, X) against its constant term -(f U0)^4
        assert abs(curve_function(osc, voltage, X, omega_squared=w)) <= 1e-8 * (osc.f * voltage) ** 4
        assert abs(jump.to_modal_amplitude - jump.from_modal_amplitude) > 1e-3 * jump.from_modal_amplitude
        assert abs(X - coupling_zero(osc)) > 1e-6 * X


def test_stability_of_a_curve_point_matches_the_steady_states():
    """stable_at (phase from the balance, then the slow flow) agrees with harmonic_balance's
    verdict on its own roots; of three coexisting Duffing states the middle one is the saddle."""
    from piezobeam.hb.stability import stable_at

    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    states = harmonic_balance(osc, omega=1.1, voltage=0.05)
    A = states.modal_amplitude[np.isfinite(states.modal_amplitude)]
    assert A.size == 3
    got = stable_at(osc, omega=1.1, voltage=0.05, amplitude=A)
    np.testing.assert_array_equal(got, states.stable[np.isfinite(states.modal_amplitude)])
    assert got.tolist() == [True, False, True]
    assert not stable_at(osc, omega=np.nan, voltage=0.05, amplitude=A[0])
