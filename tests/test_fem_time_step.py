"""A too-coarse Newmark step is refused, or flagged with its estimated error (issue 10, item 4)."""

import numpy as np
import pytest
from click.testing import CliRunner

from piezobeam.cli.main import main
from piezobeam.errors import PiezobeamError
from piezobeam.fem import FEModel, fe_modes, fe_response
from piezobeam.fem.newmark import warped_frequency
from piezobeam.fem.response import steps_for_error, time_step_error
from piezobeam.system import default_system

X_OUT, VOLTAGE = 0.37, 10.0


@pytest.fixture(scope="module")
def model():
    return FEModel.from_system(default_system())


@pytest.fixture(scope="module")
def f1(model):
    return float(fe_modes(model, count=1).frequencies_hz[0])


@pytest.fixture(scope="module")
def converged(model, f1):
    """400 and 800 steps, extrapolated.

    The estimate (the change by the extrapolation, i.e. the error of the 800-step run) is
    1e-3 of the amplitude; the extrapolated value itself is closer (the 800/1600 pair moves it
    by 4e-5).
    """
    r = fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT, steps_per_period=400)
    assert r.success and r.settled and r.time_step_error_m < 2e-3 * r.amplitude_m
    return r


def test_warped_frequency_closed_form():
    # tan(pi / 8) = sqrt(2) - 1; leading order (pi / N)^2 / 3
    assert warped_frequency(omega=1.0, steps_per_period=8) == pytest.approx(8 / np.pi * (np.sqrt(2) - 1), rel=1e-14)
    n = 1000
    assert warped_frequency(omega=1.0, steps_per_period=n) - 1 == pytest.approx((np.pi / n) ** 2 / 3, rel=1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("steps, richardson", [(8, False), (8, True), (16, False), (16, True), (32, False)])
def test_closed_form_error_against_a_fine_run(model, f1, converged, steps, richardson):
    """The closed-form estimate agrees with the actual error of the non-linear run at 10 V."""
    r = fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT, steps_per_period=steps, richardson=richardson,
                    max_time_step_error=10.0)
    actual = abs(r.amplitude_m / converged.amplitude_m - 1)
    estimate = time_step_error(model, omega=2 * np.pi * f1, point=X_OUT, steps_per_period=steps, richardson=richardson)
    assert actual > 0.5  # the resonance is missed: 0.239 mm instead of 2.66 mm at 8 steps
    assert estimate == pytest.approx(actual, rel=0.03)
    # reported: at least the closed form (more with the extrapolation's own change)
    assert r.time_step_error_m >= estimate * r.amplitude_m * (1 - 1e-12)
    if not richardson:
        assert r.time_step_error_m == pytest.approx(estimate * r.amplitude_m, rel=1e-12)


def test_too_coarse_a_step_is_refused_with_the_steps_needed(model, f1, converged):
    with pytest.raises(PiezobeamError, match=r"steps_per_period = 8 is too coarse .* estimated amplitude "
                                             r"error of 91.\d % after the extrapolation") as info:
        fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT, steps_per_period=8)
    need = int(str(info.value).split("about ")[1].split(" steps")[0])
    omega = 2 * np.pi * f1
    assert need == steps_for_error(model, omega=omega, point=X_OUT, target=0.05, start=9)
    # from there on the closed form stays below 5 % ...
    assert all(time_step_error(model, omega=omega, point=X_OUT, steps_per_period=n) <= 0.05
               for n in range(need, 4 * need, 7))
    # ... and so does the run itself, against the converged one
    r = fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT, steps_per_period=need)
    assert r.success and abs(r.amplitude_m / converged.amplitude_m - 1) < 0.05


def test_the_default_step_passes_with_a_small_estimate(model, f1, converged):
    r = fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT)
    assert r.success and abs(r.amplitude_m / converged.amplitude_m - 1) < 1e-3
    assert abs(r.amplitude_m - converged.amplitude_m) < 3 * r.time_step_error_m + 1e-3 * r.amplitude_m
    assert time_step_error(model, omega=2 * np.pi * f1, point=X_OUT, steps_per_period=200) < 1e-3


def test_max_time_step_error_is_checked(model, f1):
    for bad in (0.0, -1.0, np.nan, "x"):
        with pytest.raises(PiezobeamError, match="max_time_step_error must be a positive number"):
            fe_response(model, frequency_hz=f1, voltage=VOLTAGE, point=X_OUT, max_time_step_error=bad)


def test_fem_response_cli_refuses_the_coarse_step_in_one_line():
    runner = CliRunner()
    with runner.isolation() as streams:
        code = main(["fem", "response", "--steps", "8", "--voltage", "10"])
    err = streams[1].getvalue().decode()
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "too coarse" in err and "estimated amplitude error of 91.3 %" in err
    assert "settled" not in streams[0].getvalue().decode()


def test_a_response_more_sensitive_than_the_linear_scheme_is_flagged(model, f1, converged):
    """The a posteriori flag: a corrected estimate above the target fails the response.

    (On the paper's set-up the non-linear runs move between N and 2N steps within a few
    percent of what the linear scheme predicts, so the flag is exercised directly.)
    """
    from piezobeam.fem.response import _with_time_step_error

    r = _with_time_step_error(converged, 0.01, 0.2, 0.05)
    assert not r.success and "differ 20 times more than the linearised model predicts" in r.message
    assert r.amplitude_m == converged.amplitude_m and r.time_step_error_m == pytest.approx(0.2 * r.amplitude_m)
    kept = _with_time_step_error(converged, 1e-6, 1e-6, 0.05)
    assert kept.success and kept.time_step_error_m == converged.time_step_error_m
