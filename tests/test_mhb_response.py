"""The public API: results, JSON, plots, "auto" harmonics, how a path reports its end, bad input."""

import json
import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from piezobeam.errors import PiezobeamError
from piezobeam.mhb import Ending, PolynomialModel, backbone, frequency_response, voltage_response
from piezobeam.mhb.continuation import Settings

BAND = (0.5 / (2 * math.pi), 1.6 / (2 * math.pi))


def duffing(gamma=0.1, damping=0.05):
    return PolynomialModel([[1.0]], [[damping]], [[1.0]], [(0, gamma, [3])], [(0, 0.18, [0])])


@pytest.fixture(scope="module")
def frf():
    return frequency_response(duffing(), voltage=1.0, band_hz=BAND, harmonics=5)


def test_json_has_the_documented_keys(frf):
    data = json.loads(json.dumps(frf.to_dict()))
    assert set(data) >= {"path", "bifurcations", "success", "message", "harmonics", "status", "ending",
                         "result_status"}
    assert len(data["path"]) == frf.size
    point = data["path"][0]
    assert set(point) == {"frequency_hz", "voltage_v", "amplitude_m", "harmonics_m", "peak_m", "stable"}
    assert len(point["harmonics_m"]) == frf.harmonics + 1 and point["amplitude_m"] == point["harmonics_m"][1]
    assert [set(b) for b in data["bifurcations"]] == [{"kind", "frequency_hz", "voltage_v", "amplitude_m"}] * 2
    assert data["bifurcations"][0]["kind"] == "fold" and data["ending"] == "completed"
    assert (data["status"] == "completed" and data["result_status"] == "success"
            and all(data[k] == v for k, v in frf.counters.items()))
    # the peak of a signal is at least its fundamental and at most the sum of its harmonics
    for p in data["path"]:
        assert p["amplitude_m"] <= p["peak_m"] * (1 + 1e-12) <= sum(p["harmonics_m"]) * (1 + 1e-12)


def test_arrays_are_read_only_and_counters_are_filled(frf):
    with pytest.raises(ValueError):
        frf.amplitude_m[0] = 1.0
    with pytest.raises(ValueError):
        frf.coefficients[0, 0, 0] = 1.0
    assert frf.nfev >= frf.steps > 10 and frf.success and frf.ending is Ending.COMPLETED
    assert frf.coefficients.shape == (frf.size, 2 * 5 + 1, 1)


def test_plot_draws_stable_solid_and_unstable_dashed_and_marks_bifurcations(frf):
    ax = Figure().add_subplot()
    assert frf.plot(ax=ax) is ax
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert {"-", "--"} <= styles
    markers = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(markers) == 1 and len(markers[0].get_xdata()) == 2
    assert frf.plot() is not None


def test_auto_harmonics_raises_h_until_the_share_is_small():
    path = frequency_response(duffing(gamma=0.5), voltage=1.0, band_hz=BAND, harmonics="auto",
                              share_tolerance=1e-6, stability=False)
    assert path.harmonics_converged and path.highest_share <= 1e-6 and path.harmonics > 3
    lower = frequency_response(duffing(gamma=0.5), voltage=1.0, band_hz=BAND, harmonics=path.harmonics - 2,
                               share_tolerance=1e-6, stability=False)
    assert lower.harmonics_converged is False and "raise the number of harmonics" in lower.message
    assert f"H = {path.harmonics}" in path.message


def test_a_path_that_runs_out_of_steps_says_where():
    path = frequency_response(duffing(), voltage=1.0, band_hz=BAND, harmonics=3, max_steps=5)
    assert not path.success and path.ending is Ending.MAX_STEPS
    assert path.size == 6 and "frequency" in path.message and "5 steps" in path.message


class Blowup:
    """A Duffing oscillator whose force is undefined beyond |q| = 1 (NaN)."""

    def __init__(self):
        self._m = duffing()
        self.n, self.degree, self.output, self.pattern = 1, 3, np.ones(1), self._m.pattern
        self.mass, self.damping, self.stiffness = self._m.mass, self._m.damping, self._m.stiffness

    def force(self, q, u):
        return np.where(np.abs(q) > 1.0, np.nan, self._m.force(q, u))

    def force_jacobian(self, q, u):
        return self._m.force_jacobian(q, u)


def test_failed_steps_are_retried_smaller_and_the_end_is_reported():
    path = frequency_response(Blowup(), voltage=1.0, band_hz=BAND, harmonics=3,
                              settings=Settings(step_min=1e-4))
    assert not path.success and path.ending is Ending.STEP_TOO_SMALL
    assert path.rejected > 5 and 0.95 < path.peak_m.max() < 1.05   # ends at the edge |q| = 1
    assert "smallest step" in path.message and "frequency" in path.message


def test_voltage_path_runs_from_rest_to_the_maximum():
    path = voltage_response(duffing(), frequency_hz=1.0 / (2 * math.pi), voltage_max=2.0, harmonics=3)
    assert path.success and path.voltage_v[0] == 0 and path.voltage_v[-1] == 2.0
    assert path.parameter == "voltage" and path.amplitude_m[0] == 0
    assert np.all(np.diff(path.amplitude_m) > 0) and path.stable.all()


def test_amplitude_limit_stops_the_path():
    path = frequency_response(duffing(), voltage=1.0, band_hz=BAND, harmonics=3, amplitude_max_m=1.0)
    assert path.success and path.ending is Ending.STOPPED and "amplitude limit" in path.message
    assert path.amplitude_m[-1] > 1.0 >= path.amplitude_m[-2]


@pytest.mark.parametrize("kwargs, name", [
    (dict(band_hz=(0.2, 0.1)), "band_hz"),
    (dict(band_hz=(-0.1, 0.2)), "band_hz[0]"),
    (dict(band_hz=0.2), "band_hz"),
    (dict(voltage=-1.0), "voltage"),
    (dict(voltage="a"), "voltage"),
    (dict(harmonics=0), "harmonics"),
    (dict(harmonics="many"), "harmonics"),
])
def test_bad_arguments_name_the_keyword(kwargs, name):
    args = dict(voltage=1.0, band_hz=BAND, harmonics=3) | kwargs
    with pytest.raises(PiezobeamError) as err:
        frequency_response(duffing(), **args)
    assert str(err.value).startswith(f"{name}:")


def test_backbone_json_has_no_stability():
    bb = backbone(duffing(), mode=0, harmonics=3, amplitude_max=1.0).to_dict()
    assert bb["parameter"] == "amplitude" and all(p["stable"] is None for p in bb["path"])


def test_a_downward_path_finds_the_same_folds(frf):
    down = frequency_response(duffing(), voltage=1.0, band_hz=BAND, harmonics=5, reverse=True)
    assert down.success and down.frequency_hz[0] == BAND[1] and down.frequency_hz[-1] == BAND[0]
    up = sorted(b.frequency_hz for b in frf.bifurcations)
    assert np.allclose(sorted(b.frequency_hz for b in down.bifurcations), up, rtol=1e-9)
