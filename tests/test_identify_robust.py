"""Identification under careless and hostile input (issue 10): memory, validation, verdicts."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from piezobeam.cli.main import main
from piezobeam.errors import PiezobeamError
from piezobeam.identify import fit, read_csv, synthesize
from piezobeam.identify.statistics import subspaces
from piezobeam.modal import exact_modes

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "data"
NL = ("youngs_modulus_2", "d31_2")


def cli(*args):
    """(exit code, stdout, stderr) of ``piezobeam ARGS`` run through click's test runner."""
    runner = CliRunner()
    with runner.isolation() as streams:
        code = main([str(a) for a in args])
    return code, streams[0].getvalue().decode(), streams[1].getvalue().decode()


def one_error_line(code, out, err, *fragments):
    """The CLI refused with exit 2 and one error line holding every fragment."""
    assert code == 2 and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_subspaces_memory_scales_with_the_rows_kept():
    """10^6 rows x 2 columns: the n x n left singular factor (8 TB) is never formed."""
    rng = np.random.default_rng(0)
    n = 1_000_000
    J = np.column_stack([rng.standard_normal(n), np.linspace(0, 1, n)])
    data = subspaces(J, 1e-6)
    # the same analysis from the 2 x 2 normal matrix (an independent route): eigenvalues of
    # (J D)^T (J D) are the squared singular values
    Je = J / np.linalg.norm(J, axis=0)
    eig = np.sort(np.linalg.eigvalsh(Je.T @ Je))[::-1]
    assert np.allclose(data.singular_values**2, eig, rtol=1e-10)
    assert data.rank == 2 and np.all(data.null_component == 0)


def test_subspaces_with_fewer_rows_than_columns_complete_the_null_space():
    J = np.array([[1.0, 2.0, 0.0]])
    data = subspaces(J, 1e-6)
    assert data.rank == 1 and data.vectors.shape == (3, 3)
    assert np.allclose(data.vectors @ data.vectors.T, np.eye(3))
    assert data.null_space.shape == (2, 3)


# -- item 5: synth never writes NaN rows ---------------------------------------------------

def test_synthesize_takes_the_frequency_by_keyword_only(system):
    # the frequency trap: a positional 15.58 could be read as Hz or rad/s; it is refused, naming
    # the keyword, and the keyword call gives the curve at 15.58 Hz
    with pytest.raises(PiezobeamError, match=r"synthesize: pass the frequency as frequency_hz= \(Hz\); every "
                                             r"argument after system, voltages is keyword-only"):
        synthesize(system, [10.0, 20.0], 15.58)
    assert np.all(synthesize(system, [10.0, 20.0], frequency_hz=15.58).frequency_hz == 15.58)


def test_synthesize_refuses_a_frequency_beyond_the_modes(system):
    with pytest.raises(PiezobeamError, match=r"frequency_hz: 1e\+09 Hz lies beyond the modes"):
        synthesize(system, np.linspace(5, 100, 4), frequency_hz=1e9)


def test_synthesize_refuses_a_backbone_of_an_overdamped_mode(system):
    # mode 50 of the paper's set-up: zeta = alpha / (2 omega) + beta omega / 2 > 1/sqrt(2), where
    # |H| of a single mode decreases monotonically from zero frequency: no peak, no backbone
    modes = exact_modes(system, 50)
    omega = modes.omega[49]
    zeta = system.damping.alpha / (2 * omega) + system.damping.beta * omega / 2
    assert zeta > 1 / np.sqrt(2)
    with pytest.raises(PiezobeamError, match=r"mode 50: damping ratio 1.1 >= 1/sqrt\(2\)"):
        synthesize(system, np.linspace(5, 100, 4), kind="backbone", mode=50, modal=modes)


def test_synthesize_checks_its_inputs(system, modal):
    U = np.linspace(5, 100, 4)
    for kwargs, message in (({"voltages": [5.0, np.nan]}, "voltages: every value must be finite"),
                            ({"voltages": []}, "voltages: no values given"),
                            ({"frequency_hz": np.inf}, "frequency_hz: every value must be finite"),
                            ({"mode": 0}, "mode: expected a positive integer"),
                            ({"mode": 1.5}, "mode: expected a positive integer"),
                            ({"label": "#x"}, "label: '#x' begins with '#'"),
                            ({"label": "  # x"}, "begins with '#'"),
                            ({"label": "a\nb"}, "spans several lines")):
        args = {"voltages": U, "frequency_hz": 15.4, "modal": modal, **kwargs}
        if "mode" in kwargs:
            args["frequency_hz"] = None
        with pytest.raises(PiezobeamError, match=message.replace("(", r"\(")):
            synthesize(system, **args)


def test_synth_cli_refuses_instead_of_writing_nan_rows(tmp_path):
    out = tmp_path / "x.csv"
    base = ["synth", "--voltage-range", "5", "100", "--count", "4", "--out", out]
    one_error_line(*cli(*base, "--frequency", "1e9"), "1e+09 Hz lies beyond the modes")
    one_error_line(*cli(*base, "--mode", "50", "--kind", "backbone"), "mode 50", "no resonance peak")
    one_error_line(*cli(*base, "--label", "#x", "--frequency", "15.4"), "label: '#x'")
    assert not out.exists()
    # a label that merely contains '#' is fine and reads back as written
    code, _, err = cli(*base, "--label", "run#2", "--frequency", "15.4")
    assert code == 0, err
    (curve,) = read_csv(out)
    assert curve.label == "run#2" and len(curve) == 4 and np.all(np.isfinite(curve.amplitude))


# -- item 16: fit() options at the public boundary ------------------------------------------

@pytest.mark.parametrize("f_scale", [0.0, -1.0, np.nan, np.inf, "x"])
def test_fit_refuses_a_bad_f_scale(system, modal, f_scale):
    (curve,) = read_csv(EXAMPLES / "amplitude_15.42Hz.csv")
    with pytest.raises(PiezobeamError, match="f_scale"):
        fit(system, curve, NL, loss="soft_l1", f_scale=f_scale, modal=modal)


def test_fit_refuses_starts_of_parameters_not_fitted_and_outside_bounds(system, modal):
    (curve,) = read_csv(EXAMPLES / "amplitude_15.42Hz.csv")
    with pytest.raises(PiezobeamError, match="start: alpha is not fitted"):
        fit(system, curve, NL, start={"alpha": -1.0}, modal=modal)
    with pytest.raises(PiezobeamError, match=r"start: alpha = -1 1/s lies outside its bounds \[0, inf\]"):
        fit(system, curve, ["alpha"], start={"alpha": -1.0}, modal=modal)
    with pytest.raises(PiezobeamError, match="start: d31_2: expected a finite number"):
        fit(system, curve, NL, start={"d31_2": np.nan}, modal=modal)
    for key, value in (("starts", 0), ("starts", 2.5), ("starts", True), ("rtol", 0.0),
                       ("tolerance", np.nan), ("max_nfev", -3)):
        with pytest.raises(PiezobeamError, match=key):
            fit(system, curve, NL, modal=modal, **{key: value})


def test_identify_cli_option_errors_are_one_line():
    data = EXAMPLES / "amplitude_15.42Hz.csv"
    base = ["identify", data, "--fit", "d31_2", "--starts", "1"]
    for value in ("0", "nan", "-1", "inf"):
        one_error_line(*cli(*base, "--loss", "soft_l1", "--f-scale", value), "f_scale", "positive finite")
    one_error_line(*cli(*base, "--start", "alpha=-1"), "start: alpha is not fitted")


def test_a_label_beginning_with_hash_cannot_empty_a_file(tmp_path, system, modal):
    """What identify would have read: the rows of such a label are comments."""
    from piezobeam.identify import write_csv
    from piezobeam.identify.data import parse_csv

    good = synthesize(system, np.linspace(5, 100, 3), frequency_hz=15.4, modal=modal, label="x")
    text = write_csv(tmp_path / "x.csv", good)
    with pytest.raises(PiezobeamError):
        parse_csv(text.replace("\nx,", "\n#x,"))  # the file a '#x' label made: no data rows


# -- item 2: no "identified" on data that determine nothing --------------------------------

def _csv(path, amplitudes_mm, frequency_hz=15.42):
    U = np.linspace(5, 100, len(amplitudes_mm))
    rows = "".join(f"c,amplitude,1,{u},{frequency_hz},{a},370\n" for u, a in zip(U, amplitudes_mm))
    path.write_text("curve,kind,mode,voltage_V,frequency_Hz,amplitude_mm,point_mm\n" + rows)
    return path


def _json_fit(*args):
    import json

    code, out, err = cli("identify", *args, "--fit", "youngs_modulus_2,d31_2", "--starts", "2", "--json")
    assert code == 0, err
    return json.loads(out)


def test_pure_noise_is_not_identified(tmp_path):
    rng = np.random.default_rng(0)
    data = _csv(tmp_path / "noise.csv", rng.uniform(0.1, 2.0, 20))
    result = _json_fit(data)
    assert result["identifiable"] == [] and result["rms_residual"] > 0.3
    for e in result["parameters"].values():
        assert e["determined"] and not e["identifiable"]
        lo, hi = e["interval_95"]
        assert lo < 0 < hi and "includes zero" in e["status"]
    assert result["goodness_of_fit"]["test"] == "lack-of-fit"
    code, out, _ = cli("identify", data, "--fit", "youngs_modulus_2,d31_2", "--starts", "2")
    assert code == 0 and not re.search(r"(?<!not )identified", out, re.IGNORECASE)
    assert "goodness of fit (lack-of-fit)" in out and "includes zero" in out


def test_all_zero_amplitudes_are_inconsistent_and_not_identified(tmp_path):
    result = _json_fit(_csv(tmp_path / "zero.csv", np.zeros(20)))
    gof = result["goodness_of_fit"]
    # the data have no scatter at all (noise 0) while the model cannot reach zero amplitude
    assert gof["noise"] == 0 and gof["consistent"] is False and gof["p_value"] == 0
    assert result["identifiable"] == []
    assert any("no parameter is called identified" in w for w in result["warnings"])
    assert any("every measured amplitude is zero" in w for w in result["warnings"])


def test_zero_voltage_data_determine_nothing(system, modal):
    curve = synthesize(system, [0.0, 0.0, 0.0], frequency_hz=15.42, modal=modal)
    result = fit(system, curve, ["d31_2"], modal=modal, starts=1)
    assert result.identifiable == () and not result.parameters["d31_2"].determined
    assert any("every measured voltage is zero" in w for w in result.warnings)


def test_one_twenty_point_curve_does_not_identify_e2(system, modal):
    """The 15.42 Hz example alone: E2 and d31_2 are only fixed together (correlation 1)."""
    (curve,) = read_csv(EXAMPLES / "amplitude_15.42Hz.csv")
    result = fit(system, curve, NL, modal=modal, starts=2)
    e2 = result.parameters["youngs_modulus_2"]
    assert e2.determined and not e2.identifiable and "youngs_modulus_2" not in result.identifiable
    lo, hi = e2.interval
    assert lo < 0 < hi  # includes zero ...
    assert lo < -1.4e18 < hi  # ... and, honestly, the true value
    assert result.goodness_of_fit.consistent  # the model is right; the data are too few
    assert any("to narrow the interval" in s for s in result.suggestions)


def test_both_example_curves_identify_within_their_intervals(system, modal):
    curves = read_csv(EXAMPLES / "amplitude_15.42Hz.csv") + read_csv(EXAMPLES / "amplitude_15.73Hz.csv")
    result = fit(system, curves, NL, modal=modal, starts=2)
    assert result.identifiable == NL and result.goodness_of_fit.consistent
    for name, truth in (("youngs_modulus_2", -1.4e18), ("d31_2", -0.03596)):
        lo, hi = result.parameters[name].interval
        assert lo < truth < hi and hi / lo < 10  # same sign, within a decade
    # the files were made with 1 % relative noise: the model-free estimate from the scatter
    # of neighbouring points finds it (40 points: within 30 %)
    assert 0.007 < result.goodness_of_fit.noise < 0.013
    # stated correctly, the chi-square test agrees; understated fivefold, it rejects
    stated = fit(system, curves, NL, modal=modal, starts=2, noise=0.01)
    assert stated.goodness_of_fit.test == "chi-square" and stated.goodness_of_fit.consistent
    assert stated.identifiable == NL
    low = fit(system, curves, NL, modal=modal, starts=2, noise=0.002)
    assert low.goodness_of_fit.consistent is False and low.identifiable == ()
    assert all("does not describe the data" in e.verdict for e in low.parameters.values())


def test_a_wrong_model_is_caught_by_the_residual_structure(system, modal):
    """Damping held 5x too large: the fit is systematically off, both tests reject."""
    from dataclasses import replace

    from piezobeam.system import Damping

    curves = read_csv(EXAMPLES / "amplitude_15.42Hz.csv") + read_csv(EXAMPLES / "amplitude_15.73Hz.csv")
    wrong = replace(system, damping=Damping(5 * system.damping.alpha, 5 * system.damping.beta))
    result = fit(wrong, curves, NL, modal=modal, starts=2)
    gof = result.goodness_of_fit
    assert gof.consistent is False and gof.p_value < 1e-6 and gof.runs_p_value < 1e-4
    assert gof.runs < gof.runs_expected / 2
    assert result.identifiable == ()


def test_no_degrees_of_freedom_left_means_not_identified(system, modal):
    curve = synthesize(system, [40.0, 80.0], frequency_hz=15.42, noise=0.01, seed=4, modal=modal)
    result = fit(system, curve, NL, modal=modal, starts=1)
    assert result.identifiable == ()
    assert all("no degrees of freedom" in e.verdict for e in result.parameters.values() if e.determined)


def test_noise_from_scatter_against_a_known_noise():
    """Unequally spaced points on a curved trend with known Gaussian noise."""
    from piezobeam.identify.goodness import noise_from_scatter

    rng = np.random.default_rng(1)
    x = np.sort(rng.uniform(0, 1, 20_000))
    trend = 1.0 + x + 0.5 * x**2
    y = trend * (1 + 0.02 * rng.standard_normal(x.size))
    sigma, m = noise_from_scatter([x], [y], [y])
    assert m == x.size - 2 and sigma == pytest.approx(0.02, rel=0.03)
    # a straight line without noise has no scatter at all
    sigma, _ = noise_from_scatter([x], [2 + 3 * x], [np.ones_like(x)])
    assert sigma < 1e-12


def test_zero_scatter_gives_no_noise_estimate_and_no_verdict():
    # three measured points on a straight line: their scatter is exactly zero, which is no
    # estimate of the noise (one pseudo-residual); the lack-of-fit test is not made, rather than
    # an F of infinity calling any non-zero residual inconsistent
    from piezobeam.identify.goodness import goodness_of_fit

    x = np.array([10.0, 20.0, 30.0])
    y = 1e-4 * x
    gof = goodness_of_fit([np.array([0.01, -0.02, 0.01])], 1, [x], [y], [y])
    assert gof.test == "lack-of-fit" and gof.noise == 0.0 and gof.statistic is None and gof.p_value is None
    assert gof.consistent is None and "scatter of neighbouring points is zero" in gof.message
    assert "inf" not in gof.message


def test_runs_test_closed_form_and_calibration():
    from scipy import stats

    from piezobeam.identify.goodness import runs_test

    # ++++++------ (12 signs, 2 runs): mean 1 + 2 n1 n2 / n = 7, var 2 n1 n2 (2 n1 n2 - n) / (n^2 (n-1))
    runs, mean, p = runs_test([np.r_[np.ones(6), -np.ones(6)]])
    var = 2 * 36 * (72 - 12) / (144 * 11)
    assert (runs, mean) == (2, 7) and p == pytest.approx(stats.norm.cdf((2 - 7 + 0.5) / np.sqrt(var)))
    # random signs: the test rejects at 1 % about 1 % of the time (normal approximation)
    rng = np.random.default_rng(2)
    ps = np.array([runs_test([rng.standard_normal(40), rng.standard_normal(30)])[2] for _ in range(4000)])
    assert 0.003 < np.mean(ps < 0.01) < 0.02


def test_synth_then_identify_one_curve_through_the_cli(tmp_path):
    """The issue's 20-point reproducer, made and fitted with the command line alone."""
    path = tmp_path / "one.csv"
    code, _, err = cli("synth", "--voltage-range", "5", "100", "--count", "20", "--frequency", "15.42",
                       "--seed", "5", "--out", path)
    assert code == 0, err
    result = _json_fit(path)
    e2 = result["parameters"]["youngs_modulus_2"]
    assert "youngs_modulus_2" not in result["identifiable"] and not e2["identifiable"]
    assert e2["status"].startswith("not identified: its 95 % interval")
    assert result["goodness_of_fit"]["consistent"] is True
