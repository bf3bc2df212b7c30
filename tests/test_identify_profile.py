"""Profile likelihood, posterior sampling, and a fit of data made by a different model."""

import json
from dataclasses import replace

import numpy as np
import pytest

from piezobeam.identify import fit, synthesize
from piezobeam.identify.data import Curve
from piezobeam.identify.profile import profile_intervals
from piezobeam.modal import exact_modes
from piezobeam.system import Damping, default_system

TRUE = {"youngs_modulus_2": -1.4e18, "d31_2": -0.03596}


@pytest.fixture(scope="module")
def two_curves():
    system = default_system()
    modal = exact_modes(system, 3)
    f1 = modal.frequencies_hz[0]
    data = [synthesize(system, np.linspace(5, 100, 20), frequency_hz=r * f1, point=0.37, noise=0.01, seed=i,
                       modal=modal)
            for i, r in enumerate((0.99, 1.01))]
    return system, modal, data


def test_profile_equals_linearised_where_the_model_is_nearly_linear(two_curves):
    system, modal, data = two_curves
    res = fit(system, data, list(TRUE), start={"youngs_modulus_2": -1e19, "d31_2": -0.005}, modal=modal,
              noise=0.01)
    prof = profile_intervals(res)
    assert prof.success and prof.threshold == pytest.approx(3.841459, rel=1e-6)
    from piezobeam.results import SolverResult, Status

    assert isinstance(prof, SolverResult) and prof.status is Status.SUCCESS and prof.counters == {"nfev": prof.nfev}
    assert json.loads(json.dumps(prof.to_dict()))["status"] == "success"
    ax = prof.plot()
    assert prof.plot(ax) is ax
    for n, p in prof.profiles.items():
        half = 1.959964 * res.parameters[n].stderr
        assert p.credible
        assert all(abs(a - b) < 0.05 * half for a, b in zip(p.interval, p.linearised))
        assert p.interval[0] < TRUE[n] < p.interval[1]


def test_profile_end_is_where_the_refitted_cost_rises_by_the_quantile(two_curves):
    # one curve: E2 and d2 nearly collinear, the linearised interval is not credible
    system, modal, data = two_curves
    res = fit(system, data[:1], list(TRUE), modal=modal, noise=0.01, starts=2)
    prof = profile_intervals(res, ["d31_2"])
    p = prof.profiles["d31_2"]
    assert not p.credible
    lo, hi = p.interval
    assert lo is not None and hi is not None and lo < TRUE["d31_2"] < hi
    # independent: a fresh fit with d2 held at the upper end, from the system's start
    held = system.with_materials(replace(system.materials[0], d31_2=hi))
    sub = fit(held, data[:1], ["youngs_modulus_2"], modal=modal, noise=0.01, starts=4)
    rise = (np.sum(sub.residuals**2) - np.sum(res.residuals**2)) / 0.01**2
    assert rise == pytest.approx(prof.threshold, abs=0.4)


@pytest.mark.slow
def test_posterior_spread_matches_the_linearised_standard_errors(two_curves):
    pytest.importorskip("emcee")
    from piezobeam.identify.posterior import sample_posterior

    system, modal, data = two_curves
    res = fit(system, data, list(TRUE), modal=modal, noise=0.01, starts=1)
    post = sample_posterior(res, steps=400, seed=1)
    assert post.success
    for i, n in enumerate(post.names):
        assert np.std(post.samples[:, i]) == pytest.approx(res.parameters[n].stderr, rel=0.25)
        lo, hi = post.interval(n)
        assert lo < TRUE[n] < hi
    # the result protocol: status, counters, one plot rule (Axes in, Axes out), the corner apart
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from piezobeam.results import SolverResult, Status

    assert isinstance(post, SolverResult) and post.status is Status.SUCCESS and post.counters["nfev"] > 0
    assert json.loads(json.dumps(post.to_dict()))["status"] == "success"
    ax = post.plot()
    assert isinstance(ax, Axes) and post.plot(ax) is ax and len(ax.patches) == 2 * len(post.names)
    assert len(post.plot_corner().axes) == len(post.names) ** 2
    with pytest.warns(DeprecationWarning, match="plot_corner"):
        assert isinstance(post.plot(Figure()), Figure)
    assert not post.samples.flags.writeable
    from piezobeam.identify import explain

    lo, hi = post.interval(post.names[0])
    assert f"{post.names[0]:18s} mean {np.mean(post.samples[:, 0]):.4g}, 95 % credible {lo:.4g} to {hi:.4g}" \
        in explain(post)


@pytest.mark.slow
def test_no_inverse_crime_four_mode_time_integration_fitted_by_the_single_mode_balance():
    # data: the 4-mode Ritz model integrated from rest (the transient discarded once the
    # fundamental phasor settles), its fundamental at 370 mm, 1 % noise; fitted: eq. (26)
    # of one mode by the single-harmonic balance
    from piezobeam.integrate import simulate
    from piezobeam.rom import reduced_model

    system = replace(default_system(), damping=Damping(2.0, 3.165e-6))
    modal = exact_modes(system, 4)
    rom = reduced_model(system, modes=[0, 1, 2, 3], modal=modal)
    f1 = modal.frequencies_hz[0]
    V = np.linspace(10, 100, 12)
    ratios = np.array([0.99, 1.01])
    sim = simulate(rom, point=0.37, frequency_hz=(ratios * f1)[:, None], voltage=V[None, :], tol=1e-7)
    assert np.all(sim.periods_used > 100)  # started at rest: a transient was integrated through
    rng = np.random.default_rng(5)
    noisy = sim.amplitude_m * (1 + 0.01 * rng.standard_normal(sim.amplitude_m.shape))
    curves = [Curve("amplitude", V, np.full(V.size, r * f1), noisy[i], np.full(V.size, 0.37), label=f"ti-{r}")
              for i, r in enumerate(ratios)]
    res = fit(system, curves, list(TRUE), start={"youngs_modulus_2": -1e19, "d31_2": -0.005}, noise=0.01,
              modal=exact_modes(system, 3))
    assert res.goodness_of_fit.consistent
    for n, true in TRUE.items():
        e = res.parameters[n]
        assert abs(e.value - true) < 3 * e.stderr, n
    prof = profile_intervals(res)
    for n, true in TRUE.items():
        lo, hi = prof.profiles[n].interval
        assert (lo is None or lo < true) and (hi is None or true < hi)


def test_cli_profile_json_and_bad_options(tmp_path):
    import json

    from click.testing import CliRunner

    from piezobeam.cli.main import cli

    files = ["examples/data/amplitude_15.42Hz.csv", "examples/data/amplitude_15.73Hz.csv"]
    base = ["identify", *files, "--fit", "youngs_modulus_2,d31_2", "--starts", "1", "--noise", "0.01"]
    r = CliRunner().invoke(cli, [*base, "--profile", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    p = d["profile"]["profiles"]["d31_2"]
    assert p["credible"] and p["interval"][0] < d["parameters"]["d31_2"]["value"] < p["interval"][1]
    assert "parameters" in d and "goodness_of_fit" in d  # the existing keys stay
    r = CliRunner().invoke(cli, [*base, "--corner-plot", str(tmp_path / "c.png")])
    assert r.exit_code == 2 and "--corner-plot needs --posterior" in r.output


def test_profile_survives_a_warm_start_stuck_in_a_local_minimum():
    # one example file: from the estimate d2 = -0.31 the warm-started re-fit at d2 = -0.095
    # sticks (chi2 + 1.8e5) unless restarted; the profile must not close there
    from piezobeam.identify import read_measurements

    system = default_system()
    curves = read_measurements("examples/data/amplitude_15.42Hz.csv")
    res = fit(system, curves, list(TRUE), noise=0.01, starts=2)
    p = profile_intervals(res, ["d31_2"]).profiles["d31_2"]
    lo, hi = p.interval
    assert lo is not None and lo < TRUE["d31_2"] and (hi is None or TRUE["d31_2"] < hi)
    assert np.all(np.diff(p.chi2[p.grid >= res.parameters["d31_2"].value]) > 0)  # rises monotonically
    assert not p.credible  # linearised -1.13 to 0.52 against about -0.80 to 1.3


def test_profile_of_a_fit_with_a_calibrated_frequency(two_curves):
    # the frequency scale is profiled like any other parameter (its grid points scale the
    # stiffness of the uncalibrated system), and the others' re-fits calibrate it again; the
    # model is nearly linear here, so every profile interval is the linearised one
    system, modal, data = two_curves
    f1 = modal.frequencies_hz[0]
    sweep = synthesize(system, 20.0, frequency_hz=np.linspace(0.97, 1.03, 15) * f1, point=0.37, noise=0.01, seed=5,
                       modal=modal, kind="sweep")
    res = fit(system, [*data, sweep], list(TRUE), calibrate_frequency=True, noise=0.01, modal=modal, starts=1)
    prof = profile_intervals(res)
    assert prof.success and set(prof.profiles) == {*TRUE, "frequency_scale"}
    for n, p in prof.profiles.items():
        half = 1.959964 * res.parameters[n].stderr
        assert p.credible and all(abs(a - b) < 0.05 * half for a, b in zip(p.interval, p.linearised)), n
        assert p.interval[0] < {**TRUE, "frequency_scale": 1.0}[n] < p.interval[1], n
    chi2, values = res.held_fit("frequency_scale", prof.profiles["frequency_scale"].interval[1], starts=2)
    rise = (chi2 - float(res.residuals @ res.residuals)) / 0.01**2
    assert rise == pytest.approx(prof.threshold, abs=0.4) and set(values) == set(TRUE)


def test_profile_of_the_one_parameter_beside_a_calibrated_frequency(two_curves):
    # held at each grid point, d31^(2) leaves the frequency scale alone to re-fit: the fit
    # takes an empty parameter list then, and finds the scale of the data (1) within its error
    system, modal, data = two_curves
    f1 = modal.frequencies_hz[0]
    sweep = synthesize(system, 20.0, frequency_hz=np.linspace(0.97, 1.03, 15) * f1, point=0.37, noise=0.01, seed=5,
                       modal=modal, kind="sweep")
    curves = [*data, sweep]
    alone = fit(system, curves, [], calibrate_frequency=True, noise=0.01, modal=modal, starts=1)
    s = alone.parameters["frequency_scale"]
    assert list(alone.parameters) == ["frequency_scale"] and abs(s.value - 1.0) < 3 * s.stderr
    res = fit(system, curves, ["d31_2"], calibrate_frequency=True, noise=0.01, modal=modal, starts=1)
    prof = profile_intervals(res, ["d31_2"])
    p = prof.profiles["d31_2"]
    assert prof.success and p.interval[0] < TRUE["d31_2"] < p.interval[1]
