"""Steady states of non-linear models: attractors, sweeps, divergence, input checking."""

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.integrate import simulate, sweep
from piezobeam.integrate.examples import single_mode

# Hardening Duffing oscillator: p'' + 0.05 p' + p + 0.2 p^3 = 0.15 cos(Omega t)
D, EPS, FORCE = 0.05, 0.2, 0.15
DUFFING = single_mode(d=D, eps1=EPS, f=1.0)


def hb_frequency_response(a):
    """Single-harmonic balance: the two frequencies (rad/s) at which amplitude a is a steady state."""
    kappa = 1.0 + 0.75 * EPS * a**2
    g2 = (FORCE / a) ** 2
    disc = (2 * kappa - D**2) ** 2 - 4 * (kappa**2 - g2)
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    lower = np.sqrt(np.maximum(((2 * kappa - D**2) - root) / 2, 0.0))
    return lower, np.sqrt(((2 * kappa - D**2) + root) / 2)


def hb_folds():
    """(lower fold, upper fold) frequencies of the HB response curve, rad/s."""
    a = np.linspace(0.05, 5.0, 400_001)
    _, upper = hb_frequency_response(a)
    peak = np.nanargmax(np.where(np.isfinite(upper), a, np.nan))
    return float(np.nanmin(upper[:peak])), float(upper[peak])


def hb_amplitudes(omega):
    """All positive HB amplitudes at omega, ascending: roots of a cubic in A^2."""
    k = 1.0 - omega**2
    coeffs = [(0.75 * EPS) ** 2, 1.5 * EPS * k, k**2 + (D * omega) ** 2, -FORCE**2]
    r = np.roots(coeffs)
    r = np.sort(r[(np.abs(r.imag) < 1e-12) & (r.real > 0)].real)
    return np.sqrt(r)


def test_single_branch_steady_state_is_independent_of_initial_conditions():
    omega = 0.8
    r = simulate(DUFFING, point=0.0, frequency_hz=omega / (2 * np.pi), voltage=FORCE,
                 initial=[[0.0, 0.0], [3.0, 0.0], [-1.0, 2.0]])
    assert hb_amplitudes(omega).size == 1
    assert r.shape == (3,) and r.settled.all()
    np.testing.assert_allclose(r.amplitude_m, r.amplitude_m[0], rtol=5e-6)
    np.testing.assert_allclose(r.amplitude_m[0], hb_amplitudes(omega)[0], rtol=2e-3)


def test_three_branch_case_has_two_attractors():
    omega = 1.2
    lower, middle, upper = hb_amplitudes(omega)
    r = simulate(DUFFING, point=0.0, frequency_hz=omega / (2 * np.pi), voltage=FORCE, initial=[[0.0], [2.0]])
    assert r.settled.all()
    small, large = r.amplitude_m
    assert small == pytest.approx(lower, rel=2e-3)
    assert large == pytest.approx(upper, rel=1e-2)
    assert large > 3 * small
    # the two attractors really are distinct periodic solutions: each is reproduced from its end state
    again = simulate(DUFFING, point=0.0, frequency_hz=omega / (2 * np.pi), voltage=FORCE, initial=r, tol=1e-8)
    np.testing.assert_allclose(again.amplitude_m, r.amplitude_m, rtol=1e-5)


def test_sweep_up_and_down_follow_different_branches_and_jump_at_the_folds():
    s = sweep(DUFFING, band_hz=(0.12, 0.35), voltage=FORCE, point=0.0)
    assert s.success and s.up.start_settled and s.down.start_settled
    assert s.up.frequency_hz[0] < s.up.frequency_hz[-1] and s.down.frequency_hz[0] > s.down.frequency_hz[-1]
    fold_low, fold_high = hb_folds()
    up, down = s.up.jump(), s.down.jump()
    assert (up.sweep, up.direction, down.sweep, down.direction) == ("up", "down", "down", "up")
    f_up, before_up, after_up = up.frequency_hz, up.from_m, up.to_m
    f_down, before_down, after_down = down.frequency_hz, down.from_m, down.to_m
    assert before_up > 5 * after_up and after_down > 1.5 * before_down
    assert 2 * np.pi * f_up == pytest.approx(fold_high, rel=0.01)
    assert 2 * np.pi * f_down == pytest.approx(fold_low, rel=0.02)
    # inside the bistable range the quasi-static sweeps sit on the upper and the lower branch
    omega = 1.2
    lower, _, upper = hb_amplitudes(omega)
    up = np.interp(omega, 2 * np.pi * s.up.frequency_hz, s.up.amplitude_m)
    down = np.interp(-omega, -2 * np.pi * s.down.frequency_hz, s.down.amplitude_m)
    assert up == pytest.approx(upper, rel=0.02) and down == pytest.approx(lower, rel=0.02)


def test_sweep_plot_shows_both_sweeps_and_their_jumps():
    s = sweep(DUFFING, band_hz=(0.12, 0.35), voltage=FORCE, point=0.0, periods=4000)
    ax = s.plot()
    up, down = (next(line for line in ax.lines if line.get_label() == name) for name in ("sweep up", "sweep down"))
    assert up.get_color() != down.get_color()
    assert up.get_linestyle() == "-" and down.get_linestyle() == "--" and down.get_zorder() > up.get_zorder()
    arrows = [a for a in ax.texts if getattr(a, "arrow_patch", None) is not None]
    assert len(arrows) == 2
    for arrow, curve in zip(arrows, (s.up, s.down)):
        j = curve.jump()
        f, before, after = j.frequency_hz, j.from_m, j.to_m
        assert arrow.xy == pytest.approx((f, after * 1e3)) and arrow.xyann == pytest.approx((f, before * 1e3))
    assert "(Hz)" in ax.get_xlabel() and "(mm)" in ax.get_ylabel()


def test_divergence_is_reported_per_run():
    """A softening oscillator driven out of its potential well escapes; the small drive does not."""
    model = single_mode(d=0.05, eps1=-0.5, f=1.0)
    r = simulate(model, point=0.0, frequency_hz=0.9 / (2 * np.pi), voltage=[0.01, 1.0])
    assert r.success[0] and r.settled[0] and np.isfinite(r.amplitude_m[0])
    assert not r.success[1] and not r.settled[1]
    assert "diverged" in r.message[1]
    assert np.isnan(r.amplitude_m[1]) and np.isnan(r.harmonics[1]).all()


def test_unsettled_run_is_reported():
    r = simulate(single_mode(d=1e-3), point=0.0, frequency_hz=0.1, voltage=1.0, periods=20)
    assert r.success and not r.settled and r.periods_used == 20
    assert "not settled" in str(r.message) and r.relative_change > 1e-6


def test_zero_voltage_from_rest_settles_at_zero():
    r = simulate(DUFFING, point=0.0, frequency_hz=0.2, voltage=0.0)
    assert r.settled and r.amplitude_m == 0.0 and r.peak_m == 0.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(frequency_hz=-1.0, voltage=1.0), "frequencies"),
    (dict(frequency_hz=np.nan, voltage=1.0), "frequencies"),
    (dict(frequency_hz=1.0, voltage=-2.0), "voltage"),
    (dict(frequency_hz=1.0, voltage=[1.0, np.nan]), "voltage"),
    (dict(frequency_hz=[1.0, 2.0], voltage=[1.0, 2.0, 3.0]), "broadcast"),
    (dict(frequency_hz=1.0, voltage=1.0, steps_per_period=4), "steps_per_period"),
    (dict(frequency_hz=1.0, voltage=1.0, tol=0.0), "tol"),
    (dict(frequency_hz=1.0, voltage=1.0, initial=[1.0, 2.0, 3.0]), "initial"),
])
def test_bad_input_raises(kwargs, match):
    with pytest.raises(PiezobeamError, match=match):
        simulate(DUFFING, point=0.0, **kwargs)


def test_bad_sweep_input_raises():
    with pytest.raises(PiezobeamError, match="empty"):
        sweep(DUFFING, band_hz=(0.2, 0.2), voltage=0.1, point=0.0, periods=10)
    with pytest.raises(PiezobeamError, match="not both"):
        sweep(DUFFING, band_hz=(0.1, 0.2), voltage=0.1, point=0.0, periods=10, rate=0.01)
    with pytest.raises(PiezobeamError, match=r"band_hz\[0\]"):
        sweep(DUFFING, band_hz=(-0.1, 0.2), voltage=0.1, point=0.0, periods=10)


def test_stiff_highest_mode_sets_the_step():
    """The step follows the fastest mode: RK4 stays stable with a 1000x stiffer second mode."""
    from piezobeam.rom import ReducedModel

    k = np.diag([1.0, 1e6])
    model = ReducedModel(np.eye(2), 0.02 * np.eye(2), k, np.array([1.0, 1.0]), np.zeros((2, 2, 2)),
                         0.1 * np.ones((2, 2, 2, 2)) * np.eye(2)[:, :, None, None] * np.eye(2)[None, None],
                         np.zeros((2, 2)), np.zeros((2, 2, 2)),
                         lambda x, derivative=0: np.ones((2, np.size(x))))
    r = simulate(model, point=0.0, frequency_hz=0.15, voltage=0.1)
    assert r.settled and r.steps_per_period >= 2 * np.pi * 1e3 / (2 * np.pi * 0.15)
    with pytest.raises(PiezobeamError, match="unstable"):
        simulate(model, point=0.0, frequency_hz=0.15, voltage=0.1, steps_per_period=256)


def test_batch_runs_are_independent_and_chunking_is_exact():
    """A run gives the same bits alone, in a batch, and advanced in progress-bar chunks.

    (The step and the period limit are fixed here: by default both follow the batch.)
    """
    f = np.array([0.15, 0.19, 0.22])
    kw = dict(steps_per_period=128, periods=3000)
    batch = simulate(DUFFING, point=0.0, frequency_hz=f, voltage=FORCE, **kw)
    alone = simulate(DUFFING, point=0.0, frequency_hz=f[1], voltage=FORCE, **kw)
    calls = []
    chunked = simulate(DUFFING, point=0.0, frequency_hz=f, voltage=FORCE,
                       progress=lambda done, total: calls.append((done, total)), **kw)
    assert batch.amplitude_m[1] == alone.amplitude_m
    np.testing.assert_array_equal(chunked.final_state, batch.final_state)
    np.testing.assert_array_equal(chunked.periods_used, batch.periods_used)
    assert len(calls) > 1 and all(d <= t for d, t in calls)


def test_continuing_from_a_result_keeps_the_steady_state():
    first = simulate(DUFFING, point=0.0, frequency_hz=0.2, voltage=FORCE, tol=1e-9)
    again = simulate(DUFFING, point=0.0, frequency_hz=0.2, voltage=FORCE, tol=1e-9, initial=first)
    assert again.periods_used <= first.window + 1
    assert again.amplitude_m == pytest.approx(first.amplitude_m, rel=1e-8)


def test_point_is_a_position_whatever_the_model_size():
    """``point`` is always x in m; shape values go in ``shape_values``, so a one-mode model's
    point cannot be mistaken for its phi (or the other way round)."""
    by_point = simulate(DUFFING, frequency_hz=0.2, voltage=FORCE, point=0.0, tol=1e-9)
    phi = DUFFING.shape_values(np.array([0.0]))[:, 0]
    by_phi = simulate(DUFFING, frequency_hz=0.2, voltage=FORCE, shape_values=phi, tol=1e-9)
    assert by_point.point == 0.0 and by_phi.point is None
    assert by_phi.amplitude_m == pytest.approx(by_point.amplitude_m, rel=1e-12)
    with pytest.raises(PiezobeamError, match="point: expected one position"):
        simulate(DUFFING, frequency_hz=0.2, voltage=FORCE, point=[0.0])
    with pytest.raises(PiezobeamError, match="exactly one"):
        simulate(DUFFING, frequency_hz=0.2, voltage=FORCE)
    with pytest.raises(PiezobeamError, match="omega="):
        simulate(DUFFING, 0.0, 0.2, FORCE)


def test_omega_is_two_pi_frequency_hz():
    by_hz = simulate(DUFFING, frequency_hz=0.2, voltage=FORCE, point=0.0, tol=1e-9)
    by_omega = simulate(DUFFING, omega=2 * np.pi * 0.2, voltage=FORCE, point=0.0, tol=1e-9)
    assert by_omega.amplitude_m == pytest.approx(by_hz.amplitude_m, rel=1e-12)
