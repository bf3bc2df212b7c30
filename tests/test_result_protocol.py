"""Every public result follows the result protocol of piezobeam.results.

One table, ``RESULTS``: a name and a function that builds a cheap instance of the result
(tiny models, short bands, few periods).  Each entry is checked for what
docs/conventions.md ("Results") promises: a :class:`SolverResult`, a ``status`` that agrees
with ``success``, a ``to_dict()`` that ``json.dumps`` takes and that holds ``success``,
``status``, ``message`` and the counters, read-only arrays, and ``plot(ax=None)`` that
returns the Axes it drew on without opening a pyplot figure.  A package joins by adding
its results to the table.
"""

from __future__ import annotations

import enum
import functools
import inspect
import json

import numpy as np
import pytest
from matplotlib.axes import Axes

from piezobeam.results import SolverResult, Status, new_axes

OSC = dict(m=1.0, d=0.02, c=1.0, eps1=-0.1, f=1.0)


@functools.cache
def _system():
    from piezobeam.system import default_system

    return default_system()


@functools.cache
def _rom():
    from piezobeam.rom import reduced_model

    return reduced_model(_system(), modes=(0,))


@functools.cache
def _osc():
    from piezobeam.hb import SingleModeOscillator

    return SingleModeOscillator(**OSC)


@functools.cache
def _rod():
    from piezobeam.rod import preset

    return preset("pic181-rod")


def _modal():
    from piezobeam.modal import exact_modes

    return exact_modes(_system(), 2)


def _hb_steady():
    from piezobeam.hb import harmonic_balance

    return harmonic_balance(_osc(), omega=1.0, voltage=0.02)


def _hb_voltage():
    from piezobeam.hb import amplitude_vs_voltage

    return amplitude_vs_voltage(_osc(), omega=1.0, voltages=np.linspace(0.0, 0.02, 5))


def _hb_frf():
    from piezobeam.hb import frequency_response

    return frequency_response(_osc(), voltage=0.01, omega_band=(0.95, 1.1), points=60)


def _hb_backbone():
    from piezobeam.hb import backbone

    return backbone(_osc(), voltages=[0.01, 0.02], omega_band=(0.9, 1.1), points=60)


def _hb_sweep_path():
    from piezobeam.hb import sweep_path

    return sweep_path(_osc(), voltage=0.02, omega_band=(0.8, 1.1), direction="up", points=100)


def _hb_peaks():
    from piezobeam.hb import resonance_peaks

    return resonance_peaks(_osc(), voltage=0.02, omega_band=(0.8, 1.1), points=100)


def _mhb_path():
    from piezobeam.mhb import frequency_response, oscillator_model

    return frequency_response(oscillator_model(_osc()), voltage=0.02, band_hz=(0.13, 0.175), harmonics=3)


def _mhb_simulation():
    from piezobeam.mhb import oscillator_model, simulate

    return simulate(oscillator_model(_osc()), frequency_hz=0.16, voltage=0.02, periods=5, harmonics=3)


def _integrate_simulation():
    from piezobeam.integrate import harmonic_balance_start, simulate

    start = harmonic_balance_start(_rom(), frequency_hz=15.0, voltage=10.0)
    return simulate(_rom(), frequency_hz=15.0, voltage=10.0, point=0.37, initial=start, periods=50,
                    steps_per_period=64, tol=1e-4)


def _integrate_sweep():
    from piezobeam.integrate import sweep

    return sweep(_rom(), band_hz=(15.0, 16.0), voltage=10.0, point=0.37, periods=40, steps_per_period=32)


def _integrate_curve():
    return _integrate_sweep().up


def _fem_modes():
    from piezobeam.fem import fe_modes

    return fe_modes(_system(), count=2, elements=8)


def _fem_balance():
    from piezobeam.fem import FEModel, build_mesh, harmonic_balance

    model = FEModel(_system(), build_mesh(_system(), elements=8))
    return harmonic_balance(model, frequency_hz=15.6, voltage=10.0, harmonics=3)


def _fem_response():
    from piezobeam.fem import fe_response

    return fe_response(_system(), frequency_hz=10.0, voltage=10.0, elements=8, periods=8, steps_per_period=64,
                       richardson=False, min_periods=3)


def _fem_comparison():
    from piezobeam.fem import compare

    return compare([10, 20, 30], [1e-3, 2e-3, 0.0], [1.01e-3, 1.98e-3, 0.0], frequency_hz=15.6, point=0.37)


@functools.cache
def _harmonics_table():
    from piezobeam.records import Record, Records, extract_harmonics

    f, rate = 15.0, 1500.0
    t = np.arange(int(8 * rate / f)) / rate
    w = 1e-3 * np.cos(2 * np.pi * f * t - 0.3) + 2e-5 * np.cos(4 * np.pi * f * t)
    rec = Record(w, "displacement", rate, 0.0, f, voltage=10.0, point=0.37, drive=10.0 * np.cos(2 * np.pi * f * t))
    return extract_harmonics(Records((rec,)), harmonics=3)


def _record_harmonics():
    return _harmonics_table().rows[0]


def _rod_modes():
    from piezobeam.rod import rod_modes

    return rod_modes(_rod(), n=2)


def _rod_admittance():
    from piezobeam.rod import admittance

    return admittance(_rod(), modes=4, points=51)


def _rod_sweep():
    from piezobeam.rod.sweep import sweep

    fr = _rod_modes().frequency_hz[0]
    return sweep(_rod(), voltage=30.0, band_hz=(0.994 * fr, 1.004 * fr), modes=1, harmonics=1)


def _rod_fit():
    from piezobeam.rod.identify import fit_sweeps, synthesize_sweep

    rec = synthesize_sweep(_rod(), voltage=30.0, direction="up", frequency_hz=np.linspace(78300, 78600, 5),
                           harmonics=1)
    return fit_sweeps(_rod(), rec, start={"youngs_modulus_2": 1.2 * _rod().material.youngs_modulus_2},
                      harmonics=1, max_nfev=2)


def _geometry_comparison():
    from piezobeam.geometry import compare_nonlinearities

    return compare_nonlinearities(_system(), mode=0, amplitudes_m=[1e-3], shape_functions=(0,), harmonics=3)


def _periodic_response():
    from piezobeam.geometry import material_linear, with_geometry
    from piezobeam.geometry.orbit import periodic_response
    from piezobeam.mhb.models import ritz_model
    from piezobeam.rom import reduced_model

    system = with_geometry(material_linear(_system()), "inextensible")
    model = ritz_model(reduced_model(system, modes=(0,)), point=0.37)
    return periodic_response(model, frequency_hz=15.0, voltage=10.0, harmonics=3, samples_per_period=32)


_STUDY = """
[[inputs]]
path = "damping.alpha"
values = [0.15, 0.3]
[[outputs]]
kind = "modes"
count = 1
"""


def _study_run(tmp_path):
    from piezobeam.study.execute import run_study
    from piezobeam.study.file import loads_study

    return run_study(loads_study(_STUDY), tmp_path / "store.zarr", workers=0)


def _batch_result():
    from piezobeam.study.cases import evaluate_batch
    from piezobeam.study.file import loads_study

    study = loads_study(_STUDY)
    return evaluate_batch(study, 0, study.points())


def _report_result(tmp_path):
    from piezobeam.report import Step, StepOutput, run_report

    def ok(ctx):
        return StepOutput(sentence="nothing to report", keys={"one": 1.0}, data={})

    def bad(ctx):
        raise ValueError("this step fails")

    steps = [Step("ok", "a step that works", ok), Step("bad", "a step that fails", bad)]
    return run_report(_system(), tmp_path / "report", steps=steps)


@functools.cache
def _fit_result():
    from piezobeam.identify import fit, synthesize

    data = synthesize(_system(), np.linspace(10, 100, 6), frequency_hz=15.42, noise=0.01, seed=1, modal=_modal())
    return fit(_system(), data, ["d31_2"], modal=_modal(), noise=0.01, starts=1)


def _joint_result():
    from piezobeam.identify import Experiment, fit_experiments
    from piezobeam.identify.observations import parse_harmonics

    data = parse_harmonics("voltage_V,frequency_Hz,amplitude_mm,point_mm,amplitude1_se_mm\n"
                           "10,15.5,0.1,370,1e-4\n20,15.5,0.2,370,1e-4\n", "<table>")
    return fit_experiments([Experiment("a", _system(), data, modes=1)], shared=["d31_2"])


def _profile_result():
    from piezobeam.identify import profile_intervals

    return profile_intervals(_fit_result(), max_steps=4)


def _posterior():
    pytest.importorskip("emcee")
    from piezobeam.identify import sample_posterior

    return sample_posterior(_fit_result(), steps=20)


def _design_result():
    from piezobeam.identify import Candidate, design_experiment

    candidate = Candidate("one point", voltages=(20.0,), frequency_ratios=(1.0,), point=0.37)
    return design_experiment(_system(), ["alpha"], candidates=[candidate])


def _spectrum():
    from piezobeam.mhb.models.ritz import ritz_model
    from piezobeam.rom.electrostriction import periodic_state

    return periodic_state(ritz_model(_rom(), point=0.37), frequency_hz=15.0, voltage=10.0, harmonics=3)


def _rival_coefficient():
    from piezobeam.rom.electrostriction import rival_coefficient

    return rival_coefficient(_system(), frequency_hz=15.5, voltage=10.0)  # the symmetric pair: no solution


# name -> builder; a builder may take pytest's ``tmp_path`` (for results that write files)
RESULTS = {
    "modal.ModalResult": _modal,
    "hb.SteadyStates": _hb_steady,
    "hb.AmplitudeVoltage": _hb_voltage,
    "hb.FrequencyResponse": _hb_frf,
    "hb.Backbone": _hb_backbone,
    "hb.SweepPath": _hb_sweep_path,
    "hb.ResonancePeaks": _hb_peaks,
    "mhb.SteadyPath": _mhb_path,
    "mhb.Simulation": _mhb_simulation,
    "integrate.SteadyStateSimulation": _integrate_simulation,
    "integrate.FrequencySweep": _integrate_sweep,
    "integrate.SweepCurve": _integrate_curve,
    "fem.FEModes": _fem_modes,
    "fem.FEHarmonicBalance": _fem_balance,
    "fem.FEResponse": _fem_response,
    "fem.Comparison": _fem_comparison,
    "records.HarmonicsTable": _harmonics_table,
    "records.RecordHarmonics": _record_harmonics,
    "rod.RodModes": _rod_modes,
    "rod.Admittance": _rod_admittance,
    "rod.RodSweep": _rod_sweep,
    "rod.RodFit": _rod_fit,
    "geometry.GeometryComparison": _geometry_comparison,
    "geometry.PeriodicResponse": _periodic_response,
    "study.StudyRun": _study_run,
    "study.BatchResult": _batch_result,
    "report.ReportResult": _report_result,
    "identify.FitResult": _fit_result,
    "identify.JointFitResult": _joint_result,
    "identify.ProfileResult": _profile_result,
    "identify.Posterior": _posterior,
    "identify.DesignResult": _design_result,
    "rom.Spectrum": _spectrum,
    "rom.RivalCoefficient": _rival_coefficient,
}


@pytest.fixture(scope="module")
def result(request, tmp_path_factory):
    """The built result of ``RESULTS[request.param]`` (built once per module)."""
    builder = RESULTS[request.param]
    if "tmp_path" in inspect.signature(builder).parameters:
        return builder(tmp_path_factory.mktemp("result"))
    return builder()


def _arrays(obj):
    """``(name, ndarray)`` of the result's stored arrays: its dataclass fields, and the arrays
    one level inside fields that are dicts, lists or tuples.  (Properties that compute a new
    array each time are not the result's state.)"""
    for name in getattr(obj, "__dataclass_fields__", {}):
        value = getattr(obj, name)
        items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(
            value, (list, tuple)) else [(None, value)]
        for key, v in items:
            if isinstance(v, np.ndarray):
                yield (name if key is None else f"{name}[{key!r}]"), v


each_result = pytest.mark.parametrize("result", list(RESULTS), indirect=True)


@each_result
def test_is_a_solver_result_with_a_status_that_agrees_with_success(result):
    assert isinstance(result, SolverResult)
    assert isinstance(result.status, Status)
    assert (result.status is Status.SUCCESS) == bool(np.all(result.success))
    assert all(isinstance(m, str) for m in np.ravel(result.message))  # a batch of runs: one per run
    counters = result.counters
    assert isinstance(counters, dict) and all(isinstance(v, int) for v in counters.values())


@each_result
def test_to_dict_is_json_and_holds_the_core_and_the_counters(result):
    d = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    assert d["success"] == bool(np.all(result.success))
    assert Status(d.get("result_status", d["status"])) is result.status
    assert d["message"] in (str(result.message), np.asarray(result.message).tolist())
    for name, count in result.counters.items():
        assert d[name] == count, name


@each_result
def test_arrays_are_read_only(result):
    found = list(_arrays(result))
    for name, arr in found:
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr.flat[:1] = arr.flat[:1]


@each_result
def test_plot_returns_its_axes_without_pyplot(result):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    ax = result.plot()
    assert isinstance(ax, Axes)
    given = new_axes()
    assert result.plot(given) is given
    assert plt.get_fignums() == before == []


def test_the_table_holds_every_public_result_of_the_packages_on_the_protocol():
    """A result class of these packages' public names that has ``status`` is in the table."""
    import importlib

    covered = {name.split(".")[1] for name in RESULTS}
    missing = []
    packages = {pkg: f"piezobeam.{pkg}" for pkg in ("modal", "hb", "mhb", "integrate", "fem", "records", "rod",
                                                   "geometry", "study", "report", "identify")}
    packages["rom"] = "piezobeam.rom.electrostriction"
    for pkg, module_name in packages.items():
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            result_class = (inspect.isclass(obj) and not issubclass(obj, enum.Enum) and hasattr(obj, "to_dict")
                            and "success" in getattr(obj, "__dataclass_fields__", {}) | vars(obj))
            if result_class and isinstance(getattr(obj, "status", None), property) and name not in covered:
                missing.append(f"{pkg}.{name}")
    assert not missing
