"""Identification of the rod's non-linear parameters from sweeps (piezobeam.rod.identify)."""

from dataclasses import replace

import numpy as np
import pytest

from piezobeam.errors import PiezobeamError
from piezobeam.rod import preset
from piezobeam.rod.identify import RodRecord, _Objective, fit_sweeps, synthesize_sweep
from piezobeam.rod.sweep import sweep

ROD = preset("pic181-rod")
FREQ = np.linspace(78150.0, 78750.0, 25)
NAMES = ("youngs_modulus_2", "quality_factor")
HALF_OFF = replace(ROD, material=replace(ROD.material, youngs_modulus_2=-0.5e15, quality_factor=1500.0))


def noisy(records, seed, level=0.01):
    """The records with relative Gaussian amplitude noise (what a vibrometer adds)."""
    rng = np.random.default_rng(seed)
    return [RodRecord(r.frequency_hz, r.amplitude_m * (1 + level * rng.standard_normal(r.amplitude_m.size)),
                      r.voltage, r.direction) for r in records]


@pytest.fixture(scope="module")
def records():
    return [synthesize_sweep(ROD, voltage=30.0, frequency_hz=FREQ, direction=d, harmonics=1)
            for d in ("up", "down")]


def test_synthetic_sweeps_jump_where_the_continuation_folds(records):
    res = sweep(ROD, voltage=30.0, band_hz=(78000.0, 78900.0), modes=1, harmonics=1)
    for rec, f_jump in zip(records, (res.jump_up_hz, res.jump_down_hz)):
        step = np.argmax(np.abs(np.diff(rec.amplitude_m)))
        lo, hi = sorted(rec.frequency_hz[step:step + 2])
        assert lo <= f_jump <= hi
        assert abs(np.diff(rec.amplitude_m)[step]) > 0.3 * rec.amplitude_m.max()
    assert records[0].frequency_hz[0] < records[0].frequency_hz[-1]  # in sweep order
    assert records[1].frequency_hz[0] > records[1].frequency_hz[-1]


@pytest.mark.slow
def test_fit_recovers_the_assumed_values_from_a_start_half_off(records):
    fit = fit_sweeps(HALF_OFF, records, NAMES, harmonics=1)
    assert fit.success and fit.residual_rms < 1e-10
    assert fit.values["youngs_modulus_2"] == pytest.approx(ROD.material.youngs_modulus_2, rel=1e-8)
    assert fit.values["quality_factor"] == pytest.approx(ROD.material.quality_factor, rel=1e-8)
    assert set(fit.identifiable) == {"youngs_modulus_2", "quality_factor"}
    assert fit.rod.material.youngs_modulus_2 == fit.values["youngs_modulus_2"]
    assert fit.to_dict()["units"]["youngs_modulus_2"] == "Pa"


def test_a_fit_keeps_its_residuals_and_counts(records):
    """The residuals a stopped fit keeps (NaN where no branch reaches a point) are those its
    least-squares solver ended on: their RMS, with the solver's stand-in for NaN, is
    ``residual_rms``, which comes from the solver's own residual vector."""
    from piezobeam.results import Status

    fit = fit_sweeps(HALF_OFF, records, NAMES, harmonics=1, max_nfev=2)
    assert fit.residuals.shape == (sum(r.frequency_hz.size for r in records), 2)
    filled = np.where(np.isfinite(fit.residuals), fit.residuals, 1e3)
    assert fit.residual_rms == pytest.approx(np.sqrt(np.mean(filled**2)), rel=1e-12)
    assert not fit.success and fit.status is Status.NOT_CONVERGED
    assert fit.counters == {"nfev": fit.nfev, "njev": fit.njev} and fit.njev >= 1
    assert fit.records == tuple(records) and fit.frequency_scale_hz == pytest.approx(60.0)
    ax = fit.plot()
    assert len(ax.lines) == 2 * len(records)


def test_the_misfit_is_a_smooth_function_of_the_parameters(records):
    """Central differences of the residuals in E_c^(2) converge at their order, h^2 (the
    differences of successive halvings shrink by 4): the states are solved at the data
    frequencies, not read off the continuation's polyline, whose vertices move with the
    parameters."""
    scale = np.array([1e15, 2000.0])
    objective = _Objective(ROD, records, NAMES, scale, modes=1, harmonics=1, frequency_scale=60.0)
    x = np.array([ROD.material.youngs_modulus_2, ROD.material.quality_factor]) / scale

    def central(h):
        e = np.array([h, 0.0])
        return (objective.residual(x + e) - objective.residual(x - e)) / (2 * h)

    d = [central(h) for h in (4e-3, 2e-3, 1e-3)]
    first, second = np.linalg.norm(d[0] - d[1]), np.linalg.norm(d[1] - d[2])
    assert first / second == pytest.approx(4.0, rel=0.1)
    assert np.linalg.norm(d[2]) > 1e3 * second      # and the derivative itself is well resolved


@pytest.mark.slow
def test_fit_from_a_start_half_off_on_noisy_measured_sweeps(records):
    """1 % amplitude noise on the sweeps up and down (each with its jump): the fit from the
    start half off lands within four standard errors of the assumed values."""
    fit = fit_sweeps(HALF_OFF, noisy(records, seed=0), NAMES, harmonics=1)
    assert fit.success and set(fit.identifiable) == set(NAMES)
    assert 0.005 < fit.residual_rms < 0.02       # the noise level (two components per point, one of them 0)
    for name in NAMES:
        assert abs(fit.values[name] - getattr(ROD.material, name)) < 4 * fit.stderr[name]


@pytest.mark.slow
def test_standard_errors_match_the_scatter_of_fits_to_noisy_realisations(records):
    """The reported standard errors (from the residual variance and the Jacobian) against an
    independent route: the scatter of the fitted values over eight noise realisations.  With
    eight fits the sample standard deviation lies within a factor 0.6..1.4 of the true one
    (90 %), so the mean reported error must agree with it to a factor 2."""
    fits = [fit_sweeps(ROD, noisy(records, seed=seed), NAMES, harmonics=1) for seed in range(8)]
    assert all(f.success for f in fits)
    for name in NAMES:
        values = np.array([f.values[name] for f in fits])
        reported = np.mean([f.stderr[name] for f in fits])
        assert 0.5 < np.std(values, ddof=1) / reported < 2.0
        assert abs(values.mean() - getattr(ROD.material, name)) < 3 * reported / np.sqrt(len(fits))


def test_bad_input_is_refused(records):
    with pytest.raises(PiezobeamError, match="unknown rod parameter 'd33'"):
        fit_sweeps(ROD, records, ("d33",))
    with pytest.raises(PiezobeamError, match="no records"):
        fit_sweeps(ROD, [], ("youngs_modulus_2",))
    with pytest.raises(PiezobeamError, match="direction"):
        RodRecord(FREQ, np.ones_like(FREQ), 30.0, "sideways")
    with pytest.raises(PiezobeamError, match="positive"):
        RodRecord(FREQ, -np.ones_like(FREQ), 30.0, "up")
