"""The one result protocol (piezobeam.results): every solver's result has success, a status
enum, message, counters, a JSON-ready to_dict(), read-only arrays and plot(ax=None) -> Axes."""

import json
import sys

import numpy as np
import pytest
from matplotlib.axes import Axes

from piezobeam import hb
from piezobeam.integrate import simulate, sweep
from piezobeam.integrate.examples import single_mode
from piezobeam.results import Jump, SolverResult, Status

DUFFING = hb.SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
MODEL = single_mode(d=0.1, eps1=0.1)


def _hb_results():
    return [
        hb.harmonic_balance(DUFFING, omega=np.linspace(0.9, 1.2, 7), voltage=0.05),
        hb.amplitude_vs_voltage(DUFFING, omega=1.1, voltages=[0.01, 0.05]),
        hb.frequency_response(DUFFING, omega_band=(0.8, 1.5), voltage=0.05, points=50),
        hb.backbone(DUFFING, omega_band=(0.8, 1.5), voltages=[0.01, 0.02]),
        hb.resonance_peaks(DUFFING, omega_band=(0.8, 1.5), voltage=0.05, points=50),
    ]


def _integrate_results():
    steady = simulate(MODEL, omega=1.0, voltage=[0.05, 0.1], point=0.0)
    swept = sweep(MODEL, band_hz=(0.1, 0.3), voltage=0.3, point=0.0, periods=200)
    return [steady, swept, swept.up]


@pytest.fixture(scope="module")
def fem_results():
    from piezobeam.fem import FEModel, fe_modes, harmonic_balance
    from piezobeam.modal import exact_modes
    from piezobeam.system import default_system

    model = FEModel.from_system(default_system(), elements=20)
    return [fe_modes(model, count=2), harmonic_balance(model, frequency_hz=15.4, voltage=10.0, harmonics=2),
            exact_modes(default_system(), 3)]


def _check(result):
    assert isinstance(result, SolverResult)
    assert isinstance(result.status, Status)
    assert (result.status is Status.SUCCESS) == bool(np.all(result.success))
    messages = np.atleast_1d(result.message)  # a batch of runs has one per run
    assert all(isinstance(m, str) and m for m in messages.ravel())
    assert all(isinstance(v, int) for v in result.counters.values())
    text = json.dumps(result.to_dict(), allow_nan=False)  # plain JSON: NaN written as null
    out = json.loads(text)
    # the engine's paths keep "status" in JSON for the continuation's outcome (docs/json.md)
    assert out.get("result_status", out["status"]) == result.status.value and set(result.counters) <= set(out)
    for value in vars(result).values():
        if isinstance(value, np.ndarray) and value.size:
            with pytest.raises(ValueError):
                value.flat[0] = 0
    assert isinstance(result.plot(), Axes)


@pytest.mark.parametrize("index", range(5))
def test_hb_results_follow_the_protocol(index):
    _check(_hb_results()[index])


@pytest.mark.parametrize("index", range(3))
def test_integrate_results_follow_the_protocol(index):
    _check(_integrate_results()[index])


def test_fem_and_modal_results_follow_the_protocol(fem_results):
    for result in fem_results:
        _check(result)


def test_plots_leave_pyplot_alone():
    """plot() draws on a new Agg figure: pyplot is never imported by the library."""
    was_loaded = "matplotlib.pyplot" in sys.modules
    ax = hb.frequency_response(DUFFING, omega_band=(0.8, 1.5), voltage=0.05, points=50).plot()
    assert ax.figure.canvas.__class__.__name__ == "FigureCanvasAgg"
    assert ("matplotlib.pyplot" in sys.modules) == was_loaded


def test_a_jump_is_one_type_in_the_balance_and_the_time_integration():
    frf = hb.frequency_response(DUFFING, omega_band=(0.8, 1.5), voltage=0.05, points=50)
    swept = sweep(MODEL, band_hz=(0.1, 0.3), voltage=0.3, point=0.0, periods=400)
    jumps = list(frf.jumps) + [j for j in (swept.up.jump(), swept.down.jump()) if j is not None]
    assert len(jumps) >= 3 and all(isinstance(j, Jump) for j in jumps)
    for j in jumps:
        assert set(j.to_dict()) == {"frequency_hz", "from_m", "to_m", "direction", "sweep"}
        assert j.direction == ("up" if j.to_m > j.from_m else "down")
    # on the balance, the amplitudes at the point are |Phi(x)| times the modal ones
    shaped = hb.frequency_response(DUFFING, omega_band=(0.8, 1.5), voltage=0.05, points=50, shape_at_point=-3.0)
    for a, b in zip(frf.jumps, shaped.jumps):
        assert b.from_m == pytest.approx(3.0 * a.from_modal_amplitude) and b.omega == pytest.approx(a.omega)


def _mhb_results():
    from piezobeam import mhb

    duffing = mhb.PolynomialModel([[1.0]], [[0.05]], [[1.0]], [(0, 0.1, [3])], [(0, 0.18, [0])])
    band = (0.5 / (2 * np.pi), 1.6 / (2 * np.pi))
    frf = mhb.frequency_response(duffing, voltage=1.0, band_hz=band, harmonics=3)
    cut = mhb.frequency_response(duffing, voltage=1.0, band_hz=band, harmonics=3, max_steps=5)
    run = mhb.simulate(duffing, frequency_hz=0.15, voltage=1.0, periods=20)
    return [frf, cut, run]


def _records_results():
    from piezobeam.records import Record, extract_harmonics

    rate, f = 2000.0, 10.0
    t = np.arange(int(2.0 * rate)) / rate
    w = 1e-3 * np.cos(2 * np.pi * f * t - 0.4) + 1e-4 * np.cos(6 * np.pi * f * t)
    record = Record(response=w, quantity="displacement", sample_rate_hz=rate, start_s=0.0, frequency_hz=f, voltage=5.0,
                    drive=5.0 * np.cos(2 * np.pi * f * t), source="protocol.csv", unit="m")
    table = extract_harmonics([record], harmonics=3)
    return [table, table.rows[0]]


@pytest.mark.parametrize("index", range(3))
def test_mhb_results_follow_the_protocol(index):
    _check(_mhb_results()[index])


def test_a_path_cut_short_is_not_converged_and_says_how_it_ended():
    frf, cut, _ = _mhb_results()
    from piezobeam.mhb import Ending

    assert frf.status is Status.SUCCESS and frf.ending in (Ending.COMPLETED, Ending.LEFT_RANGE)
    assert cut.status is Status.NOT_CONVERGED and cut.ending is Ending.MAX_STEPS and not cut.success
    assert cut.to_dict()["ending"] == "max_steps" and cut.to_dict()["steps"] == cut.steps == 5


@pytest.mark.parametrize("index", range(2))
def test_records_results_follow_the_protocol(index):
    result = _records_results()[index]
    _check(result)
    # the extraction recovers the harmonics it was given (closed form: a sum of two cosines)
    amplitude = result.amplitude if result.amplitude.ndim == 1 else result.amplitude[0]
    assert amplitude[1] == pytest.approx(1e-3, rel=1e-9) and amplitude[3] == pytest.approx(1e-4, rel=1e-8)


def test_the_jumps_of_the_multi_harmonic_engine_are_the_one_jump_type():
    from piezobeam import mhb

    duffing = mhb.PolynomialModel([[1.0]], [[0.05]], [[1.0]], [(0, 0.1, [3])], [(0, 0.18, [0])])
    frf = mhb.frequency_response(duffing, voltage=1.0, band_hz=(0.5 / (2 * np.pi), 1.6 / (2 * np.pi)),
                                 harmonics=3)
    jumps = mhb.jump_destinations(frf, duffing)
    assert len(jumps) == 2 and all(isinstance(j, Jump) for j in jumps)
    for j in jumps:
        assert set(j.to_dict()) >= {"frequency_hz", "from_m", "to_m", "direction", "sweep"}
        assert j.direction == ("up" if j.to_m > j.from_m else "down") and j.omega == pytest.approx(
            2 * np.pi * j.frequency_hz)


def _chirp_sweep(duration):
    from piezobeam.records import Record
    from piezobeam.records.sweep import extract_sweep

    rate = 400.0
    t = np.arange(int(duration * rate)) / rate
    theta = 2 * np.pi * (2.0 * t + 0.5 * (1.0 / duration) * t * t)  # 2 Hz rising to 3 Hz
    record = Record(response=1e-3 * np.cos(theta - 0.3), quantity="displacement", sample_rate_hz=rate,
                    start_s=0.0, frequency_hz=2.0, voltage=1.0, drive=np.cos(theta), point=0.1,
                    source="chirp.csv")
    return extract_sweep(record, harmonics=2)


def test_sweep_harmonics_follow_the_protocol():
    """A chirp of constant response amplitude and phase lag: the windows recover both, with an
    error of first order in the sweep rate (the drive's phase is interpolated linearly within
    each cycle while the chirp's is quadratic): half the rate, half the error."""
    fast, slow = _chirp_sweep(40.0), _chirp_sweep(80.0)
    _check(fast)
    assert fast.counters["windows"] == fast.frequency_hz.size >= 16 and fast.direction == "up"
    assert fast.jump_hz is None and fast.to_dict()["windows"] == fast.counters["windows"]
    errors = [(np.max(np.abs(s.amplitude[:, 1] / 1e-3 - 1)), np.max(np.abs(s.phase[:, 1] + 0.3)))
              for s in (fast, slow)]
    for e_fast, e_slow in zip(*errors):
        assert 1.8 < e_fast / e_slow < 2.2
    assert errors[0][0] < 2e-4 and errors[0][1] < 4e-3


@pytest.fixture(scope="module")
def electrostriction_results():
    from piezobeam.mhb.models.ritz import ritz_model
    from piezobeam.rom import reduced_model
    from piezobeam.rom.electrostriction import periodic_state, rival_coefficient, with_electrostriction
    from piezobeam.system import default_system, load

    shifted = load("examples/shifted.toml")
    model = ritz_model(reduced_model(with_electrostriction(shifted, -2e-17), modes=(0, 1)), point=0.37)
    return {Status.SUCCESS: [periodic_state(model, frequency_hz=15.5268, voltage=10.0),
                             rival_coefficient(shifted, frequency_hz=15.5268, voltage=10.0)],
            Status.NOT_CONVERGED: [periodic_state(model, frequency_hz=15.5268, voltage=10.0, max_iter=1)],
            Status.NO_SOLUTION: [rival_coefficient(default_system(), frequency_hz=15.5, voltage=10.0)]}


def test_electrostriction_results_follow_the_protocol(electrostriction_results):
    """Spectrum and RivalCoefficient: the protocol, the status of each way they end, to_dict
    through JSON and back unchanged, and the --json keys they have always had."""
    from piezobeam.rom.electrostriction import RivalCoefficient

    old_keys = {"Spectrum": {"frequency_hz", "voltage", "harmonics_m", "success", "message", "iterations",
                             "residual"},
                "RivalCoefficient": {"coefficients_m2_per_V2", "second_without_m", "third_without_m",
                                     "second_per_coefficient", "frequency_hz", "voltage", "success", "message",
                                     "evaluations"}}
    for status, results in electrostriction_results.items():
        for result in results:
            _check(result)
            assert result.status is status
            out = result.to_dict()
            assert json.loads(json.dumps(out, allow_nan=False)) == out
            assert old_keys[type(result).__name__] | {"status"} <= set(out)
            assert out["status"] == status.value and out["success"] == (status is Status.SUCCESS)
            with pytest.raises(AttributeError):
                result.success = not result.success
            if isinstance(result, RivalCoefficient):
                assert out["evaluations"] == result.evaluations == 3 + int(np.isfinite(result.coefficients).sum())
            else:
                assert out["harmonics_m"] == result.harmonics.tolist()
                assert len(out["phase_rad"]) == result.harmonics.size
