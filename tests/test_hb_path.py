"""What a slow sweep reaches: HB sweep paths, jump destinations and resonance peaks, checked
against closed forms (Duffing) and against slow time-integrated sweeps of the same equation."""

import numpy as np
import pytest

from piezobeam.hb import SingleModeOscillator, free_backbone, frequency_response, harmonic_balance
from piezobeam.hb.path import resonance_peaks, sweep_path
from piezobeam.hb.slowflow import settle

SOFT = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)


def test_softening_duffing_sweep_down_passes_the_top_on_the_backbone_and_jumps_down():
    """Nayfeh & Mook: the peak of a weakly damped Duffing oscillator lies on the backbone
    omega^2 = omega0^2 + 3/4 eps1 A^2 / m, with A = F / (d omega)."""
    r = resonance_peaks(SOFT, voltage=0.02, omega_band=(0.8, 1.1), points=300)
    down = r.down
    assert down.peak_kind == "top" and r.top_reachable.all()
    assert down.peak_omega == pytest.approx(float(free_backbone(SOFT, down.peak_modal_amplitude)), rel=1e-3)
    assert down.peak_modal_amplitude == pytest.approx(0.02 / (SOFT.d * down.peak_omega), rel=2e-3)
    (jump,) = down.jumps
    assert jump.direction == "down" and jump.omega < down.peak_omega
    lower = harmonic_balance(SOFT, omega=jump.omega * (1 - 1e-4), voltage=0.02).modal_amplitude[0]
    assert jump.to_modal_amplitude == pytest.approx(lower, rel=1e-6)  # only one state is left there
    # the sweep up meets the other fold and jumps up onto the upper branch
    (up_jump,) = r.up.jumps
    assert (up_jump.direction == "up" and up_jump.omega > jump.omega
            and r.up.peak_modal_amplitude < down.peak_modal_amplitude)


def test_slow_flow_reaches_each_stable_state_from_nearby_and_p_zero_without_drive():
    omega, u = 0.95, 0.01
    st = harmonic_balance(SOFT, omega=omega, voltage=u)
    for A, phi, stable in zip(st.modal_amplitude[: st.count], st.phase[: st.count], st.stable[: st.count]):
        if stable:
            end = settle(SOFT, omega=omega, voltage=u, start=complex(1.02 * A * np.exp(1j * (phi + 0.01))))
            assert end.success and end.amplitude == pytest.approx(A, rel=1e-9)
    end = settle(SOFT, omega=omega, voltage=0.0, start=0.1 + 0.0j)
    assert end.success and end.amplitude == 0.0


def test_frf_jumps_land_where_the_slow_flow_goes_not_on_the_nearest_state():
    """A crossing curve (the coupling f + 3/4 g A^2 changes sign): the sweep-down fold lies
    below the top, and the nearest stable state at the fold is the unreachable upper part."""
    osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=-0.02, f=1.0, g=-2.0)
    u = 0.02
    r = resonance_peaks(osc, voltage=u, omega_band=(0.85, 1.05), points=400)
    fr = frequency_response(osc, voltage=u, omega_band=(0.85, 1.05), points=400)
    for path in (r.up, r.down):
        for j in path.jumps:
            assert any(abs(k.omega - j.omega) < 1e-12 and k.to_modal_amplitude == j.to_modal_amplitude
                       for k in fr.jumps)
            # the landing state is stable and lies just past the fold
            past = j.omega * (1 + 1e-4 if j.sweep == "up" else 1 - 1e-4)
            st = harmonic_balance(osc, omega=past, voltage=u)
            assert np.any(st.stable & np.isclose(st.modal_amplitude, j.to_modal_amplitude, rtol=1e-9))


# ---- against slow time-integrated sweeps of the same single-mode equation -----------------

CASES = [(0, u, (15.34, 15.66)) for u in (10.0, 40.0, 100.0)] + [(1, u, (93.0, 101.0)) for u in (10.0, 40.0, 100.0)]


@pytest.fixture(scope="module")
def paper():
    from piezobeam.modal import exact_modes
    from piezobeam.system import default_system

    system = default_system()
    return system, exact_modes(system, 2)


@pytest.mark.slow
@pytest.mark.parametrize("mode,voltage,band", CASES)
def test_reported_peaks_and_jumps_agree_with_a_slow_time_integrated_sweep(paper, mode, voltage, band):
    from piezobeam.integrate import sweep
    from piezobeam.integrate._coefficients import pack
    from piezobeam.integrate.sweep import default_rate
    from piezobeam.rom import reduced_model

    system, modal = paper
    rom = reduced_model(system, modes=(mode,), modal=modal)
    osc = SingleModeOscillator.from_model(rom)
    phi = abs(float(rom.shape_values([system.default_point])[0, 0]))
    hb = resonance_peaks(osc, voltage=voltage, omega_band=(2 * np.pi * band[0], 2 * np.pi * band[1]))
    # the slower mode 1 (time constant 11 s) is swept at a fifth of the default rate
    rate = default_rate(pack(rom), band_hz=band) * (0.2 if mode == 0 else 1.0)
    ti = sweep(rom, band_hz=band, voltage=voltage, point=system.default_point, rate=rate, steps_per_period=48)
    for path, curve in ((hb.up, ti.up), (hb.down, ti.down)):
        f_hz = path.omega / (2 * np.pi)
        order = np.argsort(f_hz)

        def hb_at(f):
            return phi * np.interp(f, f_hz[order], path.modal_amplitude[order])  # noqa: B023 - used in this iteration only

        # the resonance peak: the largest quasi-steady amplitude of the sweep.  At a top or a
        # fold it does not depend on the rate; just after a jump up (the landing) a sweep of
        # finite rate is still ringing, and the peak is where it has settled on the branch.
        f_peak, a_peak = curve.peak()
        expected = phi * path.peak_modal_amplitude if path.peak_kind in ("top", "fold") else hb_at(f_peak)
        assert a_peak == pytest.approx(expected, rel=0.04)
        if not path.jumps:
            continue
        jump = max(path.jumps, key=lambda j: abs(np.log(j.to_modal_amplitude / j.from_modal_amplitude)))
        ti = curve.jump()
        f, left, settled = ti.frequency_hz, ti.from_m, ti.to_m
        assert ti.to_frequency_hz == curve.jump_settled_frequency()
        assert (settled > left) == (jump.direction == "up")
        assert f == pytest.approx(jump.frequency_hz, rel=5e-4)
        # where the sweep settled after the jump, it sits on the branch the HB jump lands on
        assert settled == pytest.approx(hb_at(curve.jump_settled_frequency()), rel=0.06)


@pytest.mark.parametrize("mode,band", [(0, (0.97, 1.01)), (1, (0.9, 1.02))])
def test_fast_reachable_peak_is_the_peak_of_the_sweep_paths(paper, mode, band):
    """reachable_peak (two climbs, exact folds and tops) against the grid-walked sweep paths."""
    from piezobeam.hb import mode_oscillator
    from piezobeam.hb.path import reachable_peaks

    system, _ = paper
    osc = mode_oscillator(system, mode, system.default_point).oscillator
    w0 = osc.natural_frequency
    voltages = np.array([5.0, 20.0, 60.0, 100.0])
    amp, omega, sweep, kind, top_a, _ = reachable_peaks(osc, voltages)
    for u, a, w, s, k, t in zip(voltages, amp, omega, sweep, kind, top_a):
        r = resonance_peaks(osc, voltage=u, omega_band=(band[0] * w0, band[1] * w0))
        assert r.peak.peak_kind == k and r.peak.direction == s
        assert a == pytest.approx(r.peak_modal_amplitude, rel=1e-12) and w == pytest.approx(r.peak_omega, rel=1e-12)
        # where the peak is a fold, the first top lies above it and no sweep reaches it
        if k == "fold":
            assert t > a and np.isfinite(r.unreachable_top[0])
        else:
            assert t == pytest.approx(a, rel=1e-12)


@pytest.mark.slow
def test_consistent_reading_of_table2_runs_away_along_the_backbone(paper):
    """docs/paper-notes.md section 8: under the consistent reading a sweep down never folds;
    it follows the backbone to about 180 mm at 8 Hz (slopes over 0.5 rad, strains far past
    the section law's maximum)."""
    from piezobeam.hb import mode_oscillator
    from piezobeam.modal import exact_modes
    from piezobeam.system.section import moment_peak_strain

    system = paper[0].with_convention("consistent")
    m = mode_oscillator(system, 0)
    phi = abs(m.shape_at_point)
    for f_hz, expected_mm in ((15.0, 63.7), (14.0, 97.5)):
        st = harmonic_balance(m.oscillator, omega=2 * np.pi * f_hz, voltage=100.0)
        assert (phi * np.nanmax(np.where(st.stable, st.modal_amplitude, np.nan)) * 1e3
                == pytest.approx(expected_mm, abs=0.1))
    down = sweep_path(m.oscillator, voltage=100.0, omega_band=(2 * np.pi * 8.0, 2 * np.pi * 15.8), direction="down",
                      points=800)
    assert down.success and not down.jumps
    A = down.modal_amplitude[-1]
    assert 170.0 < phi * A * 1e3 < 195.0  # 182 mm at 8 Hz: half the beam's length
    slope = A * np.abs(exact_modes(system, 1).shapes(np.linspace(0, 0.4, 2001), 1)[0]).max()
    assert slope > 0.5
    assert A * m.strain_per_unit_p > 10 * moment_peak_strain(system, 100.0)
    # the amplitude grows all the way down: the state rides up along the softening backbone
    # (whose free frequency at that amplitude, below 8 Hz, the forced state trails)
    assert np.all(np.diff(down.modal_amplitude) > 0)
    assert float(free_backbone(m.oscillator, A)) / (2 * np.pi) < 8.0
