"""Round trips: synthetic data from known parameters are fitted back; identifiability."""

from __future__ import annotations

import json

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.identify import explain, fit, synthesize
from piezobeam.identify.coefficients import scale_stiffness
from piezobeam.system import paper_to_consistent

TRUTH = {"youngs_modulus_2": -1.4e18, "d31_2": -0.03596, "alpha": 0.15, "beta": 3.165e-6}
FAR = {"youngs_modulus_2": -1.4e19, "d31_2": -0.0036, "alpha": 1.5, "beta": 3e-7}  # 10x off
NL = ["youngs_modulus_2", "d31_2"]
FAR_NL = {n: FAR[n] for n in NL}  # a start is given only for fitted parameters
ALL_FOUR = ["youngs_modulus_1", "youngs_modulus_2", "d31_1", "d31_2"]


@pytest.fixture(scope="module")
def f1(modal):
    return float(modal.frequencies_hz[0])


def _pair(system, modal, f1, noise, seed=0, ratio=0.01):
    """Amplitude-vs-voltage curves below and above the first resonance (unique branch)."""
    U = np.linspace(5, 100, 20)
    return [synthesize(system, U, frequency_hz=(1 - ratio) * f1, point=0.37, noise=noise, seed=seed, modal=modal,
                       label="below"),
            synthesize(system, U, frequency_hz=(1 + ratio) * f1, point=0.37, noise=noise, seed=seed + 1, modal=modal,
                       label="above")]


def _backbone2(system, modal, noise, seed=9):
    return synthesize(system, np.linspace(5, 100, 12), point=0.37, noise=noise, seed=seed,
                      kind="backbone", mode=2, modal=modal, label="backbone 2")


def test_noise_free_round_trip_from_far_starts(system, modal, f1):
    result = fit(system, _pair(system, modal, f1, 0.0, ratio=0.03), NL, start=FAR_NL, modal=modal)
    for name in NL:
        assert result.values[name] == pytest.approx(TRUTH[name], rel=1e-6)
    assert result.identifiable == tuple(NL) and result.success
    assert result.convention == "paper" and result.cost < 1e-20


def test_noisy_round_trip_within_three_standard_errors(system, modal, f1):
    result = fit(system, _pair(system, modal, f1, 0.01, seed=2), NL, start=FAR_NL, modal=modal)
    for name in NL:
        e = result.parameters[name]
        assert e.identifiable and e.stderr is not None and e.stderr < 0.5 * abs(e.value)
        assert abs(e.value - TRUTH[name]) < 3 * e.stderr
    assert result.rank == 2 and np.isfinite(result.correlation).all()
    assert result.correlation[0, 0] == pytest.approx(1.0)
    rms = np.sqrt(np.mean(result.residuals**2))
    assert 0.005 < rms < 0.015  # the 1 % noise, dof-corrected
    assert not result.alternatives


def test_round_trip_through_resonance_with_a_fold(system, modal, f1):
    sweep = synthesize(system, 60.0, frequency_hz=np.linspace(0.97 * f1, 1.01 * f1, 40), point=0.37, noise=0.0,
                       kind="sweep", modal=modal)
    assert np.max(np.abs(np.diff(sweep.amplitude))) > 0.3 * np.max(sweep.amplitude)  # a jump
    result = fit(system, sweep, NL, start=FAR_NL, modal=modal)
    for name in NL:
        assert result.values[name] == pytest.approx(TRUTH[name], rel=1e-6)


def test_default_labels_and_residual_panels_per_swept_quantity(system, modal, f1):
    U = np.linspace(5, 100, 10)
    curves = [synthesize(system, U, frequency_hz=f, point=0.37, noise=0.01, seed=i, modal=modal)
              for i, f in enumerate((0.99 * f1, 1.01 * f1))]
    curves.append(synthesize(system, 20.0, frequency_hz=np.linspace(0.97 * f1, 1.02 * f1, 12), point=0.37, noise=0.01,
                             seed=3, kind="sweep", modal=modal))
    names = [c.name for c in curves]
    assert len(set(names)) == 3
    assert names[0] == f"amplitude-mode1-{0.99 * f1:.5g}Hz" and names[2] == "sweep-mode1-20V"
    fig = fit(system, curves, NL, start={n: TRUTH[n] for n in NL}, modal=modal, starts=1).plot_overview()
    residual_axes = fig.axes[3:]
    assert [ax.get_xlabel() for ax in residual_axes] == ["voltage amplitude U0 (V)", "frequency (Hz)"]
    legends = [[t.get_text() for t in ax.get_legend().get_texts()] for ax in residual_axes]
    assert legends == [names[:2], names[2:]]


def test_all_four_nonlinear_parameters_are_not_identifiable_on_symmetric_data(system, modal, f1):
    result = fit(system, _pair(system, modal, f1, 0.01, seed=2), ALL_FOUR, modal=modal)
    assert result.rank == 2
    assert result.identifiable == ("youngs_modulus_2",)
    assert set(result.not_identifiable) == {"youngs_modulus_1", "d31_1", "d31_2"}
    start = system.material("PIC151")
    for name in ("youngs_modulus_1", "d31_1"):
        e = result.parameters[name]
        assert e.stderr is None and not e.fitted and e.value == getattr(start, name)
    assert result.parameters["d31_2"].stderr is None
    assert np.isnan(result.correlation[0]).all()
    assert sum(not c.determined for c in result.combinations) == 2
    assert any("youngs_modulus_1 is not identifiable" in w for w in result.warnings)
    assert any("asymmetric layout" in s and "2 Omega" in s for s in result.suggestions)
    # what the data do determine: E_c^(2) and gamma2
    g2, g2_err, _ = result.derived["gamma2"]
    assert g2_err is not None and abs(g2 - start.gamma2) < 3 * g2_err
    e2 = result.parameters["youngs_modulus_2"]
    assert abs(e2.value - TRUTH["youngs_modulus_2"]) < 3 * e2.stderr


def test_damping_needs_two_modes(system, modal, f1):
    one = fit(system, _pair(system, modal, f1, 0.01, seed=2), NL + ["alpha", "beta"], modal=modal)
    assert set(one.not_identifiable) == {"alpha", "beta"}
    zeta, zeta_err, _ = one.derived["damping_ratio_1"]
    omega1 = 2 * np.pi * f1
    true_zeta = TRUTH["alpha"] / (2 * omega1) + TRUTH["beta"] * omega1 / 2
    assert zeta_err is not None and abs(zeta - true_zeta) < 3 * zeta_err
    assert any("another mode" in s for s in one.suggestions)
    # both starts too large: holding one would leave the other no room above zero
    stuck = fit(system, _pair(system, modal, f1, 0.0), ["alpha", "beta"], modal=modal, starts=2,
                start={"alpha": 1.5, "beta": 3e-5})
    assert stuck.cost < 1e-20 and set(stuck.not_identifiable) == {"alpha", "beta"}
    assert stuck.derived["damping_ratio_1"][0] == pytest.approx(true_zeta, rel=1e-6)

    curves = _pair(system, modal, f1, 0.01, seed=2) + [_backbone2(system, modal, 0.01)]
    two = fit(system, curves, NL + ["alpha", "beta"], start=FAR, modal=modal)
    assert two.identifiable == ("youngs_modulus_2", "d31_2", "alpha", "beta")
    for name, e in two.parameters.items():
        assert abs(e.value - TRUTH[name]) < 3 * e.stderr


def test_frequency_calibration(system, modal, f1):
    stiffer = scale_stiffness(system, 1.01)
    curves = _pair(stiffer, modal, 1.01 * f1, 0.0, ratio=0.02)
    fixed = fit(system, curves, NL, modal=modal, natural_frequency_hz=1.01 * f1)
    assert fixed.calibration.scale == pytest.approx(1.01, rel=1e-12) and not fixed.calibration.fitted
    assert fixed.calibration.natural_frequency_hz == pytest.approx(1.01 * f1, rel=1e-9)
    assert fixed.cost < 1e-18
    fitted = fit(system, curves, NL, modal=modal, calibrate_frequency=True)
    assert fitted.calibration.fitted and fitted.calibration.scale == pytest.approx(1.01, rel=1e-7)
    target = stiffer.material("PIC151")
    for name in NL:
        assert fitted.values[name] == pytest.approx(getattr(target, name), rel=1e-6)
    assert "frequency_scale" in fitted.identifiable
    assert "calibrated (fitted)" in explain(fitted)
    uncalibrated = fit(system, curves, NL, modal=modal, starts=2)
    assert uncalibrated.calibration is None and uncalibrated.cost > 1e3 * fitted.cost


def test_robust_loss_resists_an_outlier(system, modal, f1):
    curves = _pair(system, modal, f1, 0.0, ratio=0.03)
    amplitude = curves[0].amplitude.copy()
    amplitude[12] *= 1.5
    curves[0] = curves[0].with_amplitude(amplitude)
    plain = fit(system, curves, NL, modal=modal, starts=2)
    robust = fit(system, curves, NL, modal=modal, starts=2, loss="soft_l1", f_scale=0.01)
    for name in NL:
        assert abs(robust.values[name] / TRUTH[name] - 1) < 0.2 * abs(plain.values[name] / TRUTH[name] - 1)


def test_consistent_convention_from_a_wrong_sign_start(system, modal, f1):
    consistent = system.with_convention("consistent")
    truth = consistent.with_materials(paper_to_consistent(system.material("PIC151")))
    curves = _pair(truth, modal, f1, 0.0, ratio=0.03)
    result = fit(consistent, curves, NL, modal=modal)  # starts from Table 2: d31_2 of the wrong sign
    assert result.convention == "consistent"
    assert result.values["d31_2"] == pytest.approx(truth.material("PIC151").d31_2, rel=1e-6)


def test_validation_of_the_second_resonance(system, modal, f1):
    result = fit(system, _pair(system, modal, f1, 0.01, seed=2), NL, start=FAR_NL, modal=modal)
    check = result.validate(_backbone2(system, modal, 0.01))
    assert check.mode == 2 and check.rms_relative_error < 0.05
    ax = check.plot()
    assert ax.get_xlabel().startswith("voltage")
    fig = result.plot_overview()
    assert len(fig.axes) == 3


def test_json_and_summary(system, modal, f1):
    result = fit(system, _pair(system, modal, f1, 0.01, seed=2), NL + ["alpha"], modal=modal, starts=2)
    data = json.loads(result.to_json())
    for key in ("parameters", "correlation", "identifiable", "combinations", "cost", "nfev", "convention"):
        assert key in data
    assert set(data["parameters"]["d31_2"]) >= {"value", "stderr"}
    assert isinstance(data["combinations"][0], str) and "acts on" in data["combinations"][0]
    assert "singular values" in explain(result)
    with pytest.warns(DeprecationWarning, match="explain"):
        assert result.summary() == explain(result)  # the old name still reads
    # the result protocol (src/piezobeam/results.py), like scipy's OptimizeResult
    from piezobeam.results import SolverResult, Status

    assert isinstance(result, SolverResult) and data["status"] == result.status.value
    assert result.status is (Status.SUCCESS if result.success else Status.NOT_CONVERGED)
    assert result.counters == {"nfev": result.nfev} and result.nfev > 0
    assert list(result.x) == [result.parameters[n].value for n in NL + ["alpha"]]
    assert not result.residuals.flags.writeable and not result.correlation.flags.writeable
    ax = result.plot()
    assert ax.get_xlabel() == "voltage amplitude U0 (V)" and len(ax.get_lines()) == 3  # two curves, zero line


def test_parameter_names_are_checked(system, modal, f1):
    with pytest.raises(PiezobeamError, match="youngs_modulus_1, youngs_modulus_2, d31_1, d31_2, alpha, beta"):
        fit(system, _pair(system, modal, f1, 0.0), ["youngs_modulus_3"], modal=modal)
    with pytest.raises(PiezobeamError, match="unknown material"):
        fit(system, _pair(system, modal, f1, 0.0), NL, material="PZT", modal=modal)
    with pytest.raises(PiezobeamError, match="not both"):
        fit(system, _pair(system, modal, f1, 0.0), NL, modal=modal, calibrate_frequency=True,
            natural_frequency_hz=15.0)
    with pytest.raises(PiezobeamError, match="bounds of alpha: damping must not be negative"):
        fit(system, _pair(system, modal, f1, 0.0), ["alpha"], modal=modal, bounds={"alpha": (-1.0, 1.0)})
