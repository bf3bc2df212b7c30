"""Experiment design: expected standard errors against a closed form, and the layout ranking."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner

from piezobeam.cli.main import cli
from piezobeam.errors import PiezobeamError
from piezobeam.identify import explain
from piezobeam.identify.design import Candidate, design_experiment, read_candidates
from piezobeam.modal import exact_modes
from piezobeam.rom import reduced_model
from piezobeam.system import default_system


def _linear(system):
    mat = replace(system.materials[0], youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0)
    return system.with_materials(mat)


def test_damping_stderr_matches_the_closed_form_of_a_linear_oscillator():
    # without non-linear terms A = |Phi f U| / |c - m W^2 + i W (alpha m + beta c)|, so
    # dA/dalpha is known in closed form and the Fisher standard error is 1/sqrt(sum (A'/sigma)^2)
    system = _linear(default_system())
    volts, ratios, point = (20.0, 60.0, 100.0), (0.995, 1.0, 1.004), 0.37
    cand = Candidate("linear", voltages=volts, frequency_ratios=ratios, point=point)
    noise, floor = 0.01, 1e-7
    res = design_experiment(system, ["alpha"], candidates=[cand], noise=noise, noise_floor=floor)
    modal = exact_modes(system, 1)
    rom = reduced_model(system, modes=[0], modal=modal)
    m, c, f = rom.mass[0, 0], rom.stiffness[0, 0], rom.forcing[0]
    phi = abs(float(modal.shapes(np.array([point]), 0)[0, 0]))
    a, b = system.damping.alpha, system.damping.beta
    info = 0.0
    for r in ratios:
        w = r * np.sqrt(c / m)
        Z = c - m * w * w + 1j * w * (a * m + b * c)
        for u in volts:
            A = phi * abs(f) * u / abs(Z)
            dA = -A * np.real(np.conj(Z) * 1j * w * m) / abs(Z) ** 2
            info += (dA / np.hypot(floor, noise * A)) ** 2
    expected = 1 / np.sqrt(info)
    got = res.scores[0].stderr["alpha"]
    assert got == pytest.approx(expected, rel=1e-5)
    assert res.scores[0].natural_frequency_hz == pytest.approx(np.sqrt(c / m) / (2 * np.pi), rel=1e-12)


# weak-field sizes: E_c and d31 change by 10 % at a strain of 1e-4 (Table 2's d31^(1) = -37 m/V
# would make h U exceed c a thousandfold in any asymmetric layout, see the test below)
PLAUSIBLE = {"youngs_modulus_1": 6.67e13, "d31_1": 2.1e-7}


def test_table_2_d31_1_in_a_shifted_layout_gives_only_unstable_states():
    res = design_experiment(default_system(), ["d31_1"], candidates=[Candidate("shifted", shift=0.010)])
    score = res.scores[0]
    assert not res.success and not score.success and "unstable" in score.message
    from piezobeam.results import SolverResult, Status

    assert (isinstance(res, SolverResult) and res.status is Status.NO_SOLUTION
            and res.to_dict()["status"] == "no_solution")
    assert "failed: shifted" in explain(res) and res.best["d31_1"] is None
    with pytest.warns(DeprecationWarning, match="explain"):
        assert res.summary() == explain(res)  # the old name still reads


def test_predicted_harmonics_agree_with_time_integration_of_a_shifted_layout():
    # independent route for the forward model: the 1-mode Ritz model integrated in time
    from piezobeam.integrate import simulate

    system = default_system()
    cand = Candidate("shifted", shift=0.020, voltages=(80.0,), frequency_ratios=(0.995,), point=0.37,
                     record=("amplitude", "mean", "2", "3"))
    res = design_experiment(system, ["d31_1"], candidates=[cand], nominal=PLAUSIBLE, harmonics=7)
    score = res.scores[0]
    from piezobeam.identify.design import layout
    from piezobeam.identify.parameters import with_value

    variant = layout(with_value(with_value(system, "PIC151", "d31_1", PLAUSIBLE["d31_1"]), "PIC151",
                                "youngs_modulus_1", PLAUSIBLE["youngs_modulus_1"]), cand)
    rom = reduced_model(variant, modes=[0], modal=exact_modes(variant, 1))
    sim = simulate(rom, point=0.37, frequency_hz=0.995 * score.natural_frequency_hz, voltage=80.0, tol=1e-10,
                   harmonics=3, initial=None)
    h = sim.harmonics
    mean_amp, first, second, third = abs(score.prediction[1]), *score.prediction[[0, 2, 3]]
    assert first == pytest.approx(h[1], rel=1e-6)
    assert mean_amp == pytest.approx(h[0], rel=1e-4)
    assert second == pytest.approx(h[2], rel=1e-4)
    assert third == pytest.approx(h[3], rel=1e-3)
    assert second > 1e-5 * first  # 0.18 um against 3.8 mm: resolved, far above round-off


def test_a_shifted_layout_with_2_omega_ranks_above_the_symmetric_one_for_d31_1():
    system = default_system()
    rec = ("amplitude", "phase", "2", "mean")
    sym = Candidate("symmetric", record=rec)
    shifted = Candidate("shifted 10 mm", shift=0.010, record=rec)
    res = design_experiment(system, ["d31_1"], candidates=[sym, shifted], nominal=PLAUSIBLE)
    assert [s.candidate.name for s in res.scores] == ["shifted 10 mm", "symmetric"]
    by = {s.candidate.name: s for s in res.scores}
    # symmetric: q and h cancel, d1 acts only through E1 d1 = 1.4e7 in gamma2 = 2.4e9 + ...
    assert by["symmetric"].relative["d31_1"] > 1.0  # its 95 % interval would include zero
    assert by["shifted 10 mm"].relative["d31_1"] < 0.1
    # held E1 = 0, the symmetric layout does not see d1 at all
    zero = design_experiment(system, ["d31_1"], candidates=[sym], nominal={**PLAUSIBLE, "youngs_modulus_1": 0.0})
    assert not np.isfinite(zero.scores[0].stderr["d31_1"])
    assert res.best["d31_1"] == "shifted 10 mm"
    # the fundamental alone (any layout) hardly sees it: 2 Omega carries the information
    amp = design_experiment(system, ["d31_1"], candidates=[replace(shifted, record=("amplitude",))],
                            nominal=PLAUSIBLE)
    assert amp.scores[0].stderr["d31_1"] > 100 * by["shifted 10 mm"].stderr["d31_1"]
    d = res.to_dict()
    assert d["best"]["d31_1"] == "shifted 10 mm" and d["ranking"][0]["rank"] == 1
    ax = res.plot()
    assert res.plot(ax) is ax and res.status.value == d["status"] == "success" and res.counters["nfev"] == d["nfev"]
    assert ax.get_xscale() == "log" and len(ax.get_yticklabels()) == 2


def test_more_data_means_smaller_errors_as_one_over_sqrt_n():
    # the same points recorded twice: the Fisher information doubles exactly
    system = default_system()
    one = Candidate("one", voltages=(20.0, 50.0), record=("amplitude", "phase"))
    two = Candidate("two", voltages=(20.0, 50.0), frequency_ratios=(0.99, 1.01, 0.99, 1.01),
                    record=("amplitude", "phase"))
    res = design_experiment(system, ["youngs_modulus_2", "d31_2"], candidates=[one, two])
    by = {s.candidate.name: s for s in res.scores}
    for n in ("youngs_modulus_2", "d31_2"):
        assert by["two"].stderr[n] == pytest.approx(by["one"].stderr[n] / np.sqrt(2), rel=1e-6)


def test_bad_candidates_are_refused(tmp_path):
    with pytest.raises(PiezobeamError, match="record"):
        Candidate("x", record=("4",))
    with pytest.raises(PiezobeamError, match="leaves the beam"):
        design_experiment(default_system(), ["d31_1"], candidates=[Candidate("x", shift=0.3)])
    bad = tmp_path / "c.toml"
    bad.write_text('[[candidate]]\nname = "x"\nvoltages_V = ["a"]\n')
    with pytest.raises(PiezobeamError, match=r"candidate\[0\]\.voltages_V"):
        read_candidates(bad)
    r = CliRunner().invoke(cli, ["design-experiment", "--fit", "d31_1", "--candidates", str(bad)])
    assert r.exit_code == 2 and r.output.strip().count("\n") == 0 and "voltages_V" in r.output
    for text, message in (('[[candidate]]\nname = "x"\nshift = 1\n', r"candidate\[0\]: unknown key\(s\) shift"),
                          ('[[candidate]]\nshift_mm = 1\n', r"candidate\[0\]\.name: missing"),
                          ('[[candidate]]\nname = "x"\nmode = 1.5\n', r"candidate\[0\]\.mode: expected an integer"),
                          ('defaults = 1\n[[candidate]]\nname = "x"\n', r"defaults: expected a section \[defaults\]"),
                          ('[defaults]\nmode = 2\n', r"no \[\[candidate\]\] tables")):
        bad.write_text(text)
        with pytest.raises(PiezobeamError, match=rf"^{re.escape(str(bad))}: {message}"):
            read_candidates(bad)


def test_cli_json(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[defaults]\nvoltages_V = [30, 90]\nrecord = ["amplitude", "2"]\n'
                    '[[candidate]]\nname = "sym"\n[[candidate]]\nname = "shift"\nshift_mm = 10\n')
    r = CliRunner().invoke(cli, ["design-experiment", "--fit", "d31_1", "--candidates", str(path), "--json",
                                 "--at", "d31_1=2.1e-7,youngs_modulus_1=0 Pa"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert [c["name"] for c in d["ranking"]] == ["shift", "sym"]
    assert d["ranking"][1]["stderr"]["d31_1"] is None  # not determined: infinity written as null


def test_expected_standard_errors_are_those_the_fit_reports():
    # second route: the fit's Jacobian (implicit differentiation of the single-harmonic
    # balance) at noise-free data, with the noise stated, against the design's (finite
    # differences of the multi-harmonic balance); the two models differ by harmonics 3, 5
    from piezobeam.identify import fit, synthesize

    system = default_system()
    modal = exact_modes(system, 3)
    f1 = modal.frequencies_hz[0]
    volts = np.linspace(10, 100, 10)
    cand = Candidate("fundamental", voltages=tuple(volts), frequency_ratios=(0.99, 1.01), point=0.37)
    names = ["youngs_modulus_2", "d31_2", "alpha"]
    res = design_experiment(system, names, candidates=[cand], noise=0.01, noise_floor=0.0)
    data = [synthesize(system, volts, frequency_hz=r * f1, point=0.37, noise=0.0, modal=modal) for r in (0.99, 1.01)]
    fitted = fit(system, data, names, modal=modal, noise=0.01, starts=1)
    for n in names:
        assert res.scores[0].stderr[n] == pytest.approx(fitted.parameters[n].stderr, rel=2e-4), n  # 5e-5 measured
