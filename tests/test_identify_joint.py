"""The joint fit of harmonic observables: against the design's Fisher analysis, and the whole path
from time records made by the 4-mode Ritz integrator (records -> harmonics -> joint fit)."""

import json
from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import DataError, PiezobeamError
from piezobeam.identify import Candidate, design_experiment
from piezobeam.identify.candidates import layout
from piezobeam.identify.joint import Experiment, fit_experiments
from piezobeam.identify.manifest import read_manifest
from piezobeam.identify.observations import HarmonicData, parse_harmonics, read_harmonics
from piezobeam.identify.parameters import with_value
from piezobeam.system import Damping, default_system

WEAK = {"youngs_modulus_1": 6.67e13, "d31_1": 2.1e-7}  # weak-field values (docs/identification.md)


def _weak(system):
    mat = system.patches[0].material
    for n, v in WEAK.items():
        system = with_value(system, mat, n, v)
    return system


def _balance_data(model, f1, ratios, volts, se, harmonics=3, seed=None):
    """Harmonics of ``model``'s balance, stepped up in voltage at each frequency ratio, with
    se stated per component (and that much Gaussian noise added when ``seed`` is given)."""
    from piezobeam.identify.experiments import _solve
    from piezobeam.mhb import Balance

    bal = Balance(model, harmonics)
    rng = None if seed is None else np.random.default_rng(seed)
    rows = []
    for r in ratios:
        w = 2 * np.pi * r * f1
        x = bal.linear_solution(omega=w, voltage=1.0)
        for u in np.union1d(volts, np.linspace(1.0, max(volts), 40)):
            for _ in range(30):
                dx = _solve(bal.jacobian(x, omega=w, voltage=u), bal.residual(x, omega=w, voltage=u))
                x = x - dx
                if np.linalg.norm(dx) <= 1e-9 * np.linalg.norm(x):
                    break
            if np.isclose(volts, u).any():
                c = bal.output_coefficients(x)
                X = np.array([c[0]] + [complex(c[2 * k - 1], -c[2 * k]) for k in (1, 2, 3)])
                if rng is not None:
                    X = X + se * (rng.standard_normal(4) + 1j * rng.standard_normal(4))
                rows.append((u, r * f1, X))
    A = np.array([[r[2][0].real] + [abs(z) for z in r[2][1:]] for r in rows])
    P = np.array([[np.nan] + [np.angle(z) for z in r[2][1:]] for r in rows])
    se_a = np.full(A.shape, se)
    se_p = np.hstack([np.full((len(rows), 1), np.nan), se / A[:, 1:]])
    return HarmonicData([r[0] for r in rows], [r[1] for r in rows], np.full(len(rows), 0.37), A, se_a, P, se_p,
                        "<balance>", np.arange(1, len(rows) + 1))


def test_standard_errors_equal_the_designs_fisher_analysis():
    # the same experiment (one-sided layout, 2 frequencies x 5 voltages, everything recorded,
    # 10 nm per component): the joint fit's standard errors at the truth against
    # design_experiment's, two routes (Balance of ritz_model by the joint fit; the design's
    # own stepping on the coefficient templates)
    system = layout(_weak(default_system()), Candidate("one-sided", one_sided=True))
    volts = np.linspace(20, 100, 5)
    rom, model = _one_mode(system)
    data = _balance_data(model, np.sqrt(rom.stiffness[0, 0] / rom.mass[0, 0]) / (2 * np.pi), (0.99, 1.01), volts,
                         1e-8)
    exp = Experiment("one-sided", system, data, modes=(1,), harmonics=3)
    res = fit_experiments([exp], shared=list(WEAK), starts=1)
    assert res.chi2 < 1e-12 and res.success  # noise-free data of the model fitted: the truth, exactly
    for n, v in WEAK.items():
        assert abs(res.parameters[n].value / v - 1) < 1e-6
    cand = Candidate("one-sided", one_sided=True, voltages=tuple(volts), frequency_ratios=(0.99, 1.01),
                     record=("amplitude", "phase", "mean", "2", "3"), point=0.37)
    design = design_experiment(_weak(default_system()), list(WEAK), candidates=[cand], noise=0.0,
                               noise_floor=1e-8)
    for n in WEAK:
        assert abs(res.parameters[n].stderr / design.scores[0].stderr[n] - 1) < 2e-3, n


def test_harmonics_table_errors_name_file_and_line():
    with pytest.raises(DataError, match=r"t.csv:2: missing column\(s\) point_UNIT"):
        parse_harmonics("# c\nvoltage_V,frequency_Hz,amplitude_mm\n1,2,3\n", "t.csv")
    text = "voltage_V,frequency_Hz,amplitude_mm,point_mm,amplitude1_se_mm\n10,15,0.1,370,0.001\n10,15,x,370,0.001\n"
    with pytest.raises(DataError, match="t.csv:3: amplitude: not a number"):
        parse_harmonics(text, "t.csv")
    data = parse_harmonics(text.rsplit("\n", 2)[0] + "\n", "t.csv")
    assert data.available == ("amplitude",)
    with pytest.raises(DataError, match="'phase' asked for, but the table has no phases"):
        data.check_record(["amplitude", "phase"])


def test_manifest_errors(tmp_path):
    (tmp_path / "m.toml").write_text('[[experiment]]\nname = "a"\ndata = "x.csv"\nmodel = "ritz"\nmodez = 2\n')
    with pytest.raises(DataError, match=r"m.toml: experiment\[0\]: unknown key\(s\) modez"):
        read_manifest(tmp_path / "m.toml")
    (tmp_path / "m.toml").write_text('[[experiment]]\nname = "a"\n')
    with pytest.raises(DataError, match=r"experiment\[0\]: data: a harmonics table"):
        read_manifest(tmp_path / "m.toml")
    with pytest.raises(PiezobeamError, match="cannot be shared"):
        fit_experiments([object()], shared=["alpha"])


MANIFEST_SWEEP = '[[experiment]]\nname = "a"\n[[experiment.sweep]]\nvoltage_V = 100\n'
BAD_MANIFESTS = {  # text -> what the one error line names
    'fit = 3\n': r"m.toml: fit: expected a section \[fit\]",
    '[fit]\ncalibrate_frequency = "false"\n' + MANIFEST_SWEEP + 'band_Hz = [15.2, 15.9]\n':
        r"m.toml: fit.calibrate_frequency: expected true or false, got 'false'",
    '[fit]\nshare = ["alpha"]\n': r"m.toml: fit: unknown key\(s\) share",
    '[[experiment]]\nname = "a"\none_sided = "yes"\ndata = "x.csv"\n':
        r"m.toml: experiment\[0\].one_sided: expected true or false",
    MANIFEST_SWEEP: r"m.toml: experiment\[0\].sweep\[0\].band_Hz: missing",
    MANIFEST_SWEEP + 'band_Hz = [15.2, 15.9]\npeak_mm = [13.7]\n':
        r"m.toml: experiment\[0\].sweep\[0\].peak_mm: expected \[value, standard error\], got \[13.7\]",
    '[experiments]\n': r"m.toml: unknown section\(s\) experiments",
    '[fit]\n': r"m.toml: no \[\[experiment\]\] tables",
    'x = = 1\n': r"m.toml: not valid TOML",
}


@pytest.mark.parametrize("text", sorted(BAD_MANIFESTS))
def test_manifest_key_errors_name_file_table_and_key(tmp_path, text):
    (tmp_path / "m.toml").write_text(text)
    with pytest.raises(DataError, match=BAD_MANIFESTS[text]):
        read_manifest(tmp_path / "m.toml")


def test_harmonics_table_without_rows_is_refused_like_a_measurement_file():
    for text, message in (("# only\n# comments\n", "t.csv:2: empty file"),
                          ("voltage_V,frequency_Hz,amplitude_mm,point_mm\n", "t.csv:1: no data rows")):
        with pytest.raises(DataError, match=message):
            parse_harmonics(text, "t.csv")


@pytest.mark.slow
def test_round_trip_from_time_records_of_an_asymmetric_layout(tmp_path):
    # records: the one-sided layout (weak-field E_c^(1), d31^(1)) as the 4-mode Ritz model,
    # integrated from rest by the project's RK4 (transient in the record), 1 um noise per
    # sample, 2 frequencies x 5 voltages of 20 s at 4 kHz; harmonics extracted, written,
    # read by the manifest; fitted by the multi-harmonic balance (H = 3) of the 4-mode Ritz
    # model from a start 2x off, and by that of one mode, which the chi-square test must
    # reject.  Then the design ranks the layout above the symmetric one.
    from click.testing import CliRunner

    from piezobeam.cli.main import cli
    from piezobeam.modal import exact_modes
    from piezobeam.records import extract_harmonics
    from piezobeam.records.synthetic import simulated_records
    from piezobeam.rom import reduced_model
    from piezobeam.system import dumps

    true = replace(_weak(default_system()), damping=Damping(2.0, 3.165e-6))
    asym = layout(true, Candidate("one-sided", one_sided=True))
    modal = exact_modes(asym, 4)
    f1 = modal.frequencies_hz[0]
    F, U = np.meshgrid([0.99 * f1, 1.01 * f1], np.linspace(20, 100, 5), indexing="ij")
    recs = simulated_records(reduced_model(asym, modes=(0, 1, 2, 3), modal=modal), point=0.37,
                             frequency_hz=F.ravel(), voltage=U.ravel(), duration_s=20.0, sample_rate_hz=4000,
                             noise_m=1e-6, seed=3)
    table = extract_harmonics(recs, harmonics=3)
    assert table.success and np.all(table.periods_discarded > 10)  # a transient was discarded
    table.to_csv(tmp_path / "one-sided.csv")
    mat = true.patches[0].material
    start = with_value(with_value(true, mat, "d31_1", 1e-7), mat, "youngs_modulus_1", 3e13)
    (tmp_path / "beam.toml").write_text(dumps(start))
    (tmp_path / "m.toml").write_text('[fit]\nshared = ["youngs_modulus_1", "d31_1"]\nseparate = ["alpha"]\n'
                                     '[[experiment]]\nname = "one-sided"\ndata = "one-sided.csv"\n'
                                     'system = "beam.toml"\none_sided = true\nmodes = 4\n')
    r = CliRunner().invoke(cli, ["identify", "--experiments", str(tmp_path / "m.toml"), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert out["consistent"] and out["success"]
    d1 = out["parameters"]["d31_1"]
    assert d1["identifiable"]
    lo, hi = d1["interval_95"]
    assert lo < WEAK["d31_1"] < hi and d1["stderr"] < 0.03 * WEAK["d31_1"]
    e1 = out["parameters"]["youngs_modulus_1"]
    assert e1["interval_95"][0] < WEAK["youngs_modulus_1"] < e1["interval_95"][1]
    experiments, _ = read_manifest(tmp_path / "m.toml")
    single = fit_experiments([replace(experiments[0], modes=(1,))], shared=list(WEAK), separate=["alpha"])
    assert not single.consistent  # the mean and 2 Omega of the higher modes' static response are missing
    assert (abs(out["parameters"]["alpha[one-sided]"]["value"] - 2.0)
            < 3 * out["parameters"]["alpha[one-sided]"]["stderr"])
    # the design, at the weak-field values: the one-sided layout determines d31^(1); the
    # symmetric one sees it only through E_c^(1) d31^(1) in gamma2, its interval includes zero
    rec = ("amplitude", "phase", "mean", "2", "3")
    cands = [Candidate("symmetric", voltages=tuple(U[0]), record=rec),
             Candidate("one-sided", one_sided=True, voltages=tuple(U[0]), record=rec)]
    design = design_experiment(true, ["d31_1"], candidates=cands, nominal=WEAK)
    assert [s.candidate.name for s in design.scores] == ["one-sided", "symmetric"]
    assert design.scores[0].relative["d31_1"] < 0.5 < 1 < design.scores[1].relative["d31_1"]
    assert design.best["d31_1"] == "one-sided"


def test_read_harmonics_of_a_records_table(tmp_path):
    # the table piezobeam harmonics writes reads back with every column
    from piezobeam.integrate.examples import single_mode
    from piezobeam.records import extract_harmonics
    from piezobeam.records.synthetic import simulated_records

    recs = simulated_records(single_mode(d=0.5, c=(2 * np.pi * 5) ** 2, eps1=1e3), point=0.0,
                             frequency_hz=[4.0, 4.5], voltage=1.0, duration_s=8.0, sample_rate_hz=500, noise_m=1e-6)
    table = extract_harmonics(recs, harmonics=3)
    table.to_csv(tmp_path / "t.csv")
    data = read_harmonics(tmp_path / "t.csv")
    assert data.available == ("amplitude", "phase", "mean", "2", "3")
    assert np.allclose(data.amplitude[:, 1], table.amplitude[:, 1], rtol=1e-12)
    assert np.allclose(data.phase[:, 1], table.phase[:, 1]) and np.allclose(data.frequency_hz, table.frequency_hz)


def _one_mode(system, point=0.37):
    from piezobeam.mhb.models import ritz_model
    from piezobeam.modal import exact_modes
    from piezobeam.rom import reduced_model

    rom = reduced_model(system, modes=(0,), modal=exact_modes(system, 1))
    return rom, ritz_model(rom, point=point)


@pytest.mark.parametrize("voltage", [50.0, 100.0])
def test_sweep_scalars_equal_the_single_harmonic_sweeps(voltage):
    # the engine's continuation at H = 1 (symmetric layout: no mean) against piezobeam.hb's
    # slow sweeps of eq. (31): jumps up and down and the reachable peak -- at 50 V the top
    # (against hb's closed-form top, to the parabola's 1e-5), at 100 V the fold where the
    # down sweep lands (the top of the curve is unstable there), to 1e-9
    from piezobeam.hb import SingleModeOscillator, resonance_peaks, resonance_top
    from piezobeam.identify.sweeps import sweep_features

    rom, model = _one_mode(default_system())
    osc = SingleModeOscillator(m=float(rom.mass[0, 0]), d=float(rom.damping[0, 0]), c=float(rom.stiffness[0, 0]),
                               eps1=float(rom.cubic[0, 0, 0, 0]), f=float(rom.forcing[0]),
                               g=float(rom.parametric_quadratic[0, 0, 0]))
    got = sweep_features(model, voltage=voltage, band_hz=(15.2, 15.9), harmonics=1)
    ref = resonance_peaks(osc, voltage=voltage, omega_band=(2 * np.pi * 15.2, 2 * np.pi * 15.9), points=2000)
    phi = abs(float(rom.shape_values(np.array([0.37]))[0, 0]))
    assert got["jump_up_hz"] == pytest.approx(ref.up.jumps[0].omega / (2 * np.pi), rel=1e-9)
    assert got["jump_down_hz"] == pytest.approx(ref.down.jumps[0].omega / (2 * np.pi), rel=1e-9)
    best = max((ref.up, ref.down), key=lambda p: p.peak_modal_amplitude)
    if best.peak_kind == "fold":
        assert got["peak_m"] == pytest.approx(best.peak_modal_amplitude * phi, rel=1e-9)
        assert got["peak_hz"] == pytest.approx(best.peak_omega / (2 * np.pi), rel=1e-9)
    else:
        top_a, top_w = resonance_top(osc, np.array([voltage]))
        assert got["peak_m"] == pytest.approx(float(top_a[0]) * phi, rel=1e-5)
        assert got["peak_hz"] == pytest.approx(float(top_w[0]) / (2 * np.pi), rel=1e-6)
    assert best.peak_kind == {50.0: "top", 100.0: "fold"}[voltage]


def test_fit_to_jump_frequencies_and_peaks_from_a_manifest(tmp_path):
    # sweep scalars of the one-mode balance (H = 3) at the paper's values, at 60 and 100 V,
    # stated to 1 mHz and 10 um: E_c^(2) and d31^(2) from a start 1.5x off, with intervals
    from piezobeam.identify.sweeps import sweep_features
    from piezobeam.system import dumps

    system = default_system()
    _, model = _one_mode(system)
    lines = ['[fit]\nshared = ["youngs_modulus_2", "d31_2"]\n[[experiment]]\nname = "sweeps"\nsystem = "s.toml"']
    for u in (60.0, 100.0):
        f = sweep_features(model, voltage=u, band_hz=(15.2, 15.9), harmonics=3)
        lines.append(f"[[experiment.sweep]]\nvoltage_V = {u}\nband_Hz = [15.2, 15.9]\npoint_mm = 370\n"
                     f"jump_up_Hz = [{f['jump_up_hz']!r}, 1e-3]\njump_down_Hz = [{f['jump_down_hz']!r}, 1e-3]\n"
                     f"peak_mm = [{1e3 * f['peak_m']!r}, 1e-2]")
    (tmp_path / "m.toml").write_text("\n".join(lines) + "\n")
    mat = system.patches[0].material
    start = with_value(with_value(system, mat, "youngs_modulus_2", -2.1e18), mat, "d31_2", -0.054)
    (tmp_path / "s.toml").write_text(dumps(start))
    experiments, options = read_manifest(tmp_path / "m.toml")
    assert experiments[0].data is None and len(experiments[0].sweeps) == 2
    res = fit_experiments(experiments, **options)
    assert res.success and res.chi2 < 1e-8 and res.dof == 4
    for n, true in (("youngs_modulus_2", -1.4e18), ("d31_2", -0.03596)):
        e = res.parameters[n]
        assert abs(e.value / true - 1) < 1e-5 and e.interval[0] < true < e.interval[1], n


@pytest.mark.slow
def test_finite_element_data():
    # data the Ritz model did not make: the finite-element balance (the paper's mesh, H = 5)
    # of the one-sided layout at 20-100 V, 0.99 and 1.01 f1, with 0.1 um Gaussian noise per
    # component; fitted by the finite-element balance at H = 3 from a start 2x off: E_c^(1)
    # and d31^(1) within their intervals.  The 4-mode Ritz model misses a fifth of the mean
    # (the static response to the quadratic terms converges slowly in modes;
    # docs/identification.md), and the chi-square test says so.
    from piezobeam.fem import FEModel
    from piezobeam.mhb.models import fem_model
    from piezobeam.modal import exact_modes

    system = layout(_weak(default_system()), Candidate("one-sided", one_sided=True))
    f1 = exact_modes(system, 1).frequencies_hz[0]
    data = _balance_data(fem_model(FEModel.from_system(system), point=0.37), f1, (0.99, 1.01),
                         np.linspace(20, 100, 5), 1e-7, harmonics=5, seed=1)
    mat = system.patches[0].material
    start = with_value(with_value(system, mat, "d31_1", 1e-7), mat, "youngs_modulus_1", 3e13)
    fe = fit_experiments([Experiment("fe", start, data, model="fe")], shared=list(WEAK), separate=["alpha"])
    assert fe.consistent and fe.success
    for n, v in WEAK.items():
        lo, hi = fe.parameters[n].interval
        assert fe.parameters[n].identifiable and lo < v < hi, n
    ritz = fit_experiments([Experiment("ritz", start, data, modes=4)], shared=list(WEAK), separate=["alpha"])
    assert not ritz.consistent


def test_cli_identify_experiments_errors(tmp_path):
    from click.testing import CliRunner

    from piezobeam.cli.main import cli

    run = lambda *a: CliRunner().invoke(cli, ["identify", *a])  # noqa: E731
    r = run()
    assert r.exit_code != 0 and "no measurement files given" in r.output
    (tmp_path / "m.toml").write_text('[[experiment]]\nname = "a"\ndata = "t.csv"\n')
    r = run("x.csv", "--experiments", str(tmp_path / "m.toml"))
    assert r.exit_code != 0 and "not both" in r.output
    (tmp_path / "t.csv").write_text("voltage_V,frequency_Hz,amplitude_mm,point_mm,amplitude1_se_mm\n"
                                    "10,15.5,0.1,370,1e-4\n20,15.5,0.2,370,1e-4\n")
    r = run("--experiments", str(tmp_path / "m.toml"))
    assert r.exit_code != 0 and "--fit: name the shared parameters" in r.output
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--separate", "youngs_modulus_1")
    assert r.exit_code != 0 and "cannot be separate" in r.output
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--start", "alpha[a]=1")
    assert r.exit_code != 0 and "start: alpha[a] not fitted" in r.output
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--start", "alpha [ a ]=1")
    assert r.exit_code == 2 and "start: alpha[a] not fitted" in r.output  # spaces around the label
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--start", "alpha[a=1")
    assert r.exit_code == 2 and "--start: expected NAME[EXPERIMENT]=VALUE, got 'alpha[a=1'" in r.output
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--validate", "x.csv")
    assert r.exit_code != 0 and "--validate: not available with --experiments" in r.output
    r = run("--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2", "--corner-plot", str(tmp_path / "c.png"))
    assert r.exit_code != 0 and "--corner-plot needs --posterior" in r.output


@pytest.mark.slow
def test_posterior_of_a_joint_fit(tmp_path):
    # the posterior of a joint fit (residuals in standard errors, sigma = 1) against its
    # linearised standard errors, on the one-mode balance data of the profile test below
    pytest.importorskip("emcee")
    from click.testing import CliRunner

    from piezobeam.cli.main import cli
    from piezobeam.identify import sample_posterior

    system = layout(_weak(default_system()), Candidate("one-sided", one_sided=True))
    rom, model = _one_mode(system)
    f1 = np.sqrt(rom.stiffness[0, 0] / rom.mass[0, 0]) / (2 * np.pi)
    data = _balance_data(model, f1, (0.99, 1.01), np.linspace(20, 100, 5), 1e-7, seed=2)
    res = fit_experiments([Experiment("one-sided", system, data, modes=1)], shared=list(WEAK), separate=["alpha"])
    post = sample_posterior(res, steps=200, seed=1)  # std / stderr 0.89-1.06 measured
    assert post.success and post.sigma == 1.0 and post.names == res.labels
    for i, n in enumerate(post.names):
        assert np.std(post.samples[:, i]) == pytest.approx(res.parameters[n].stderr, rel=0.25), n
    lo, hi = post.interval("d31_1")
    assert lo < WEAK["d31_1"] < hi
    # the command line: --posterior and --corner-plot with --experiments (the table of the test above)
    (tmp_path / "m.toml").write_text('[[experiment]]\nname = "a"\ndata = "t.csv"\n')
    (tmp_path / "t.csv").write_text("voltage_V,frequency_Hz,amplitude_mm,point_mm,amplitude1_se_mm\n"
                                    "10,15.5,0.1,370,1e-4\n20,15.5,0.2,370,1e-4\n")
    corner = tmp_path / "corner.png"
    r = CliRunner().invoke(cli, ["identify", "--experiments", str(tmp_path / "m.toml"), "--fit", "d31_2",
                                 "--posterior", "40", "--corner-plot", str(corner), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["posterior"]["names"] == ["d31_2"] and d["posterior"]["count"] == 8 * 28 and corner.stat().st_size
    assert d["posterior"]["status"] in ("success", "not_converged") and d["posterior"]["sigma"] == 1.0


def test_profile_of_a_joint_fit():
    # the fit's profile walker on a joint fit (one-mode balance data, 0.1 um noise, one-sided
    # layout): the profile ends of d31^(1) near the linearised ones (the model is nearly
    # linear here), and a fresh fit held at the upper end from spread starts rises by 3.84
    from piezobeam.identify import profile_intervals

    system = layout(_weak(default_system()), Candidate("one-sided", one_sided=True))
    rom, model = _one_mode(system)
    f1 = np.sqrt(rom.stiffness[0, 0] / rom.mass[0, 0]) / (2 * np.pi)
    data = _balance_data(model, f1, (0.99, 1.01), np.linspace(20, 100, 5), 1e-7, seed=2)
    res = fit_experiments([Experiment("one-sided", system, data, modes=1)], shared=list(WEAK), separate=["alpha"])
    prof = profile_intervals(res, ["d31_1"])
    p = prof.profiles["d31_1"]
    assert prof.success and p.credible and prof.sigma == 1.0
    chi2, _ = res.held_fit("d31_1", p.interval[1], starts=3)
    assert abs(chi2 - res.chi2 - prof.threshold) < 0.05 * prof.threshold
    assert p.interval[0] < WEAK["d31_1"] < p.interval[1]
    # one home for the text: explain(result) for the joint fit and its profile; summary() the old name
    from piezobeam.identify import explain

    text = explain(res)
    assert f"chi2 = {res.chi2:.4g} on {res.dof}" in text and "one-sided: ritz modes [1]" in text
    assert f"{p.interval[0]:.4g} to {p.interval[1]:.4g}" in explain(prof)
    for r in (res, prof):
        with pytest.warns(DeprecationWarning, match="explain"):
            assert r.summary() == explain(r)
