"""Continuous sine-sweep records against the single-harmonic steady states and slow sweeps.

The records are made here by scipy's DOP853 (a hardening Duffing oscillator, a dwell at the
first frequency, then a linear chirp of the drive phase), with white noise; the reference is
piezobeam.hb: the steady states at each window's frequency and the folds a slow sweep jumps at.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piezobeam.errors import DataError
from piezobeam.hb import SingleModeOscillator, harmonic_balance, resonance_peaks
from piezobeam.records import Record
from piezobeam.records.sweep import extract_sweep

M, D, C, E, F, U0 = 1.0, 0.02, 1.0, 0.1, 1.0, 0.05
BAND = (0.8, 1.5)  # rad/s
DWELL, SWEEP = 600.0, 4000.0


def _chirp(direction, noise=1e-4):
    w0, w1 = BAND if direction == "up" else BAND[::-1]
    rate = (w1 - w0) / SWEEP

    def theta(t):
        return w0 * t + 0.5 * rate * np.clip(t - DWELL, 0.0, None) ** 2

    def rhs(t, y):
        p, v = y
        return [v, (F * U0 * np.cos(theta(t)) - D * v - C * p - E * p**3) / M]

    fs = 40 * max(BAND) / (2 * np.pi)
    t = np.arange(0.0, DWELL + SWEEP, 1 / fs)
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], t_eval=t, method="DOP853", rtol=1e-9, atol=1e-12)
    y = sol.y[0] + noise * np.random.default_rng(1).standard_normal(t.size)
    return Record(response=y, quantity="displacement", sample_rate_hz=fs, start_s=0.0,
                  frequency_hz=w0 / (2 * np.pi), voltage=U0, drive=U0 * np.cos(theta(t)), point=0.0,
                  source=f"chirp-{direction}")


@pytest.mark.slow
@pytest.mark.parametrize("direction", ["up", "down"])
def test_sweep_harmonics_jump_against_the_slow_sweep(direction):
    osc = SingleModeOscillator(m=M, d=D, c=C, eps1=E, f=F)
    ref = resonance_peaks(osc, voltage=U0, omega_band=BAND, points=4000)
    s = extract_sweep(_chirp(direction), harmonics=3, discard_s=DWELL)
    assert s.direction == direction
    w = 2 * np.pi * s.frequency_hz
    # the drive's phase is interpolated linearly within a cycle while the chirp's is quadratic:
    # its amplitude comes out to second order in the phase error per cycle (~1e-5 here)
    assert np.allclose(s.voltage, U0, rtol=2e-5)
    # quasi-steady far from the resonance (single-valued there) and from the ringing after a
    # jump (it decays with 2m/d = 100 s): the steady state at w (measured within 0.35 %;
    # nearer the resonance the rate's lag reaches 1.2 % at 0.95 rad/s, the ringing 1.7 % at 1.3)
    far = (w < 0.9) | (w > 1.4)
    states = harmonic_balance(osc, omega=w[far], voltage=np.full(far.sum(), U0))
    assert np.all(np.sum(np.isfinite(states.modal_amplitude), axis=1) == 1)
    expected = np.nanmax(states.modal_amplitude, axis=1)
    assert np.max(np.abs(s.amplitude[far, 1] / expected - 1)) < 5e-3
    # the jump: the up sweep leaves the upper branch a little after its fold (the rate
    # delays it: measured +0.64 %); the down sweep's lower branch steepens before its fold
    # and the jump is dated where its amplitude stops being calm (measured +1.2 %)
    fold = (ref.up if direction == "up" else ref.down).jumps[0].omega
    got = 2 * np.pi * s.jump_hz[0]
    if direction == "up":
        assert fold < got < 1.01 * fold
        # the rate lowers the peak
        assert 0.95 * ref.up.peak_modal_amplitude < s.peak_m[0] < ref.up.peak_modal_amplitude
    else:
        assert abs(got / fold - 1) < 0.015
    obs = s.observation(jump_se_hz=0.01)
    assert obs.measured == (f"jump_{direction}_hz",) and obs.voltage == pytest.approx(U0)


def test_sweep_records_refused_with_the_reason():
    t = np.arange(2000) / 100.0
    rec = Record(response=np.sin(t), quantity="displacement", sample_rate_hz=100.0, start_s=0.0,
                 frequency_hz=0.16, source="s.csv")
    with pytest.raises(DataError, match="s.csv:1: a continuous sweep needs the drive channel"):
        extract_sweep(rec)
    short = Record(response=np.sin(t[:300]), quantity="displacement", sample_rate_hz=100.0, start_s=0.0,
                   frequency_hz=0.16, drive=np.cos(t[:300]), source="s.csv")
    with pytest.raises(DataError, match="drive cycle"):
        extract_sweep(short)
    vel = Record(response=np.sin(t), quantity="velocity", sample_rate_hz=100.0, start_s=0.0, frequency_hz=0.16,
                 drive=np.cos(t), source="s.csv")
    with pytest.raises(DataError, match="displacement record"):
        extract_sweep(vel)


def test_cli_sweep_json(tmp_path):
    import json

    from click.testing import CliRunner

    from piezobeam.cli.main import cli
    from piezobeam.records import write_record

    global SWEEP
    saved, SWEEP = SWEEP, 1000.0  # a quick (faster, so cruder) sweep: only the command's path is checked
    try:
        write_record(tmp_path / "up.csv", _chirp("up"), unit="m")
    finally:
        SWEEP = saved
    r = CliRunner().invoke(cli, ["harmonics", str(tmp_path / "up.csv"), "--sweep", "--discard", str(DWELL), "--json"])
    assert r.exit_code == 0, r.output
    (s,) = json.loads(r.output)["sweeps"]
    assert s["direction"] == "up" and s["jump_hz"] is not None and len(s["frequency_hz"]) > 100
    r = CliRunner().invoke(cli, ["harmonics", str(tmp_path / "up.csv"), "--sweep", "--out", str(tmp_path / "o.csv")])
    assert r.exit_code != 0 and "--out and --plot are for stepped records" in r.output
