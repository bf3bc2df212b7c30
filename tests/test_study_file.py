"""Study files: inputs by path, designs, distributions, bad input named by its key."""

import numpy as np
import pytest
from scipy import stats

from piezobeam.cli.main import main
from piezobeam.errors import ConfigError
from piezobeam.study import evaluate_batch, load_study, loads_study
from piezobeam.study.paths import get_value, parse_path, with_values

OUTPUT = """
[[outputs]]
kind = "modes"
count = 1
"""


def study(inputs, design='method = "grid"', outputs=OUTPUT):
    return loads_study(f"[design]\n{design}\n{inputs}\n{outputs}", source="s.toml")


def error(text_inputs, **kw):
    with pytest.raises(ConfigError) as err:
        study(text_inputs, **kw)
    return str(err.value)


def test_paths_reach_tables_arrays_and_materials():
    doc = {"patches": [{"start": 0.1}], "materials": {"PIC151": {"d31_2": 1.0}}}
    assert parse_path("patches[0].start") == ("patches", 0, "start")
    assert get_value(doc, "materials.PIC151.d31_2") == 1.0
    new = with_values(doc, {"patches[0].start": 0.2})
    assert new["patches"][0]["start"] == 0.2 and doc["patches"][0]["start"] == 0.1


@pytest.mark.parametrize("path, shown", [
    ("patches[3].start", "patches[3] does not exist"),
    ("materials.PIC999.youngs_modulus", "materials.PIC999 does not exist"),
    ("beam.lenght", "unknown path 'beam.lenght'"),
    ("patches[0]..start", "is not a path"),
])
def test_an_unknown_path_is_named(path, shown):
    msg = error(f'[[inputs]]\npath = "{path}"\nvalues = [0.1]')
    assert msg.startswith("s.toml: inputs[0].path:") and shown in msg


@pytest.mark.parametrize("table, key", [
    ('distribution = "normal"\nmean = 1.0\nstd = -0.1', "inputs[0].std"),
    ('distribution = "lognormal"\nsigma = -0.2', "inputs[0].sigma"),
    ('distribution = "truncnormal"\nstd = 0.1\nlower = 0.3\nupper = 0.1', "inputs[0].upper"),
    ('lower = 0.3\nupper = 0.1', "inputs[0].upper"),
    ('distribution = "cauchy"', "inputs[0].distribution"),
])
def test_a_distribution_without_positive_width_is_named(table, key):
    msg = error(f'[[inputs]]\npath = "damping.alpha"\n{table}', design='method = "lhs"\ncount = 4')
    assert f"s.toml: {key}:" in msg


def test_other_bad_keys_are_named():
    assert "design.method" in error('[[inputs]]\npath = "damping.alpha"\nvalues = [1]', design='method = "x"')
    assert "outputs[0].kind" in error('[[inputs]]\npath = "damping.alpha"\nvalues = [1]',
                                      outputs='[[outputs]]\nkind = "x"')
    assert "outputs[0].voltage: missing" in error('[[inputs]]\npath = "damping.alpha"\nvalues = [1]',
                                                   outputs='[[outputs]]\nkind = "response"\nfrequency_hz = 15')
    assert "inputs[0].count" in error('[[inputs]]\npath = "damping.alpha"\nlower = 0\nupper = 1')


def test_invalid_cases_are_recorded_with_the_loaders_reason():
    s = study('[[inputs]]\npath = "patches[0].start"\nvalues = ["100 mm", "350 mm"]')
    r = evaluate_batch(s, 0, s.points())
    assert list(r.invalid) == [False, True]
    assert r.reason[1].startswith("patches[0].length: patch ends at 0.42 m, beyond the beam's end")
    assert np.isfinite(r.values["modes_f1_hz"][0]) and np.isnan(r.values["modes_f1_hz"][1])


def test_grid_is_the_full_factorial_in_si():
    s = study('[[inputs]]\npath = "patches[0].start"\nlower = "100 mm"\nupper = "200 mm"\ncount = 3\n'
              '[[inputs]]\npath = "damping.alpha"\nvalues = [0.1, 0.2]')
    np.testing.assert_allclose(s.points(), [[0.1, 0.1], [0.1, 0.2], [0.15, 0.1], [0.15, 0.2], [0.2, 0.1], [0.2, 0.2]])


def test_latin_hypercube_puts_one_case_in_each_stratum():
    s = study('[[inputs]]\npath = "damping.alpha"\nlower = 0\nupper = 1\n'
              '[[inputs]]\npath = "damping.beta"\nlower = 0\nupper = 1', design='method = "lhs"\ncount = 50\nseed = 2')
    for column in s.points().T:
        assert sorted(np.floor(column * 50).astype(int)) == list(range(50))


def test_distributions_have_their_moments_and_bounds():
    s = study('[[inputs]]\npath = "materials.PIC151.youngs_modulus_2"\ndistribution = "normal"\ncv = 0.2\n'
              '[[inputs]]\npath = "damping.alpha"\ndistribution = "truncnormal"\nmean = 0.15\nstd = 0.1\n'
              'lower = 0.1\nupper = 0.3\n'
              '[[inputs]]\npath = "damping.beta"\ndistribution = "lognormal"\nmedian = 3e-6\nsigma = 0.5',
              design='method = "sobol"\ncount = 4096\nseed = 1')
    e2, alpha, beta = s.points().T
    base = -1.4e18  # the default set-up's value is the mean when none is given
    assert abs(e2.mean() - base) < 0.01 * 0.2 * abs(base) and abs(e2.std() / (0.2 * abs(base)) - 1) < 0.01
    assert alpha.min() >= 0.1 and alpha.max() <= 0.3
    expected = stats.truncnorm.mean(-0.5, 1.5, loc=0.15, scale=0.1)
    assert abs(alpha.mean() - expected) < 1e-3
    assert abs(np.median(np.log(beta)) - np.log(3e-6)) < 0.01 and abs(np.log(beta).std() - 0.5) < 0.01


def test_a_store_of_another_study_is_refused_naming_the_changed_key(tmp_path, capsys):
    text = '[design]\nmethod = "grid"\n[[inputs]]\npath = "damping.alpha"\nvalues = [0.1, 0.2]\n' + OUTPUT
    path = tmp_path / "a.toml"
    path.write_text(text)
    assert main(["study", str(path), "--workers", "0", "--no-progress"]) == 0
    path.write_text(text.replace("0.2]", "0.3]"))
    assert main(["study", str(path), "--workers", "0", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: store:") and "another study" in err and "inputs[0].levels" in err
    assert "--restart" in err and len(err.splitlines()) == 1
    assert main(["study", str(path), "--workers", "0", "--no-progress", "--restart"]) == 0
    assert load_study(path).design.method == "grid"


@pytest.mark.parametrize("name", ["study-patch-position.toml", "study-uncertainty.toml"])
def test_the_example_study_files_load(name):
    from pathlib import Path

    from piezobeam.study.analysis import objective_of
    from piezobeam.study.report import map_pairs

    s = load_study(Path(__file__).parent.parent / "examples" / name)
    assert len(s.points()) == {"study-patch-position.toml": 85, "study-uncertainty.toml": 1024}[name]
    assert objective_of(s, list(s.variables()))["variable"] == "response_amplitude_m"
    assert len(map_pairs(s)) == 1
