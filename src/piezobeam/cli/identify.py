"""``piezobeam identify``: fit non-linear material parameters to measured curves."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from ..errors import PiezobeamError
from ..identify import LOSSES, PARAMETERS, RESIDUALS, explain, fit, read_measurements
from ..identify.parameters import QUANTITIES, check_names
from ..identify.problem import check_points
from ..system import dumps
from ..system.units import to_si
from .common import (
    busy,
    check_outputs,
    emit_json,
    figure_path,
    json_option,
    plot_option,
    progress,
    quantity,
    resolve_system,
)

__all__ = ["command"]


@click.command("identify")
@click.argument("data", nargs=-1, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--experiments", "manifest", type=click.Path(dir_okay=False, path_type=Path), metavar="MANIFEST.toml",
              help="Fit several experiments jointly (harmonics tables, each with its system and forward "
                   "model; docs/identification.md); --fit names the shared material parameters.")
@click.option("--separate", metavar="P1,...", help="With --experiments: parameters fitted per experiment "
              "(alpha, beta).")
@click.option("--config", "config", type=click.Path(dir_okay=False, path_type=Path),
              help="System file (TOML); default: the paper's set-up.")
@click.option("--fit", "names", metavar="P1,P2,...",
              help=f"Parameters to fit, comma-separated: {', '.join(PARAMETERS)}.")
@click.option("--start", "start_text", metavar="P=V,...",
              help="Starting values overriding the system's, e.g. youngs_modulus_2=-1e19,d31_2='-0.1 m/V'.")
@click.option("--material", help="Material whose parameters are fitted (default: the only piezo material).")
@click.option("--point", type=quantity("length", minimum=0),
              help="Measurement point for files without a point column (default: the system's).")
@click.option("--loss", type=click.Choice(LOSSES), default="linear", show_default=True,
              help="Robust loss of least squares.")
@click.option("--f-scale", type=float, default=0.05, show_default=True,
              help="Inlier residual scale of a robust loss.")
@click.option("--residuals", type=click.Choice(RESIDUALS), default="relative", show_default=True,
              help="Relative (default) or absolute residuals.")
@click.option("--starts", type=click.IntRange(1, 10_000), default=8, show_default=True,
              help="Starting points (the start and log-spread points around it).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the spread.")
@click.option("--noise", type=float, default=None, metavar="SIGMA",
              help="Standard deviation of one measurement error, if known (0.01 = 1 % for relative "
                   "residuals): the covariance uses it and the fit is checked by a chi-square test. "
                   "Default: estimated from the data.")
@click.option("--calibrate-frequency", is_flag=True,
              help="Also fit a frequency scale (stiffness scaled) to the resonance.")
@click.option("--natural-frequency", type=quantity("frequency", minimum=0, strictly=True),
              metavar="HZ", help="Calibrate the first curve's mode to this natural frequency.")
@click.option("--convention", type=click.Choice(["consistent", "paper"]),
              help="Override the system file's convention.")
@click.option("--validate", "validate_paths", multiple=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Predict the curves of this file with the fitted system (repeatable).")
@click.option("--validation-plot", type=click.Path(dir_okay=False, path_type=Path), callback=figure_path,
              help="Write the validation figure to this file.")
@click.option("--write-config", type=click.Path(dir_okay=False, path_type=Path), metavar="OUT.toml",
              help="Write the fitted system as a TOML file.")
@click.option("--profile", "profile", is_flag=True,
              help="Also profile-likelihood intervals of the fitted parameters (re-fits on a grid).")
@click.option("--posterior", type=click.IntRange(10, 10_000_000), metavar="STEPS",
              help="Also sample the posterior (emcee, extra 'bayes') for STEPS steps per walker.")
@click.option("--corner-plot", type=click.Path(dir_okay=False, path_type=Path), callback=figure_path,
              help="Corner plot of the posterior samples (with --posterior).")
@json_option
@plot_option
def command(data, manifest, separate, config, names, start_text, material, point, loss, f_scale, residuals, starts,
            seed, noise, calibrate_frequency, natural_frequency, convention, validate_paths, validation_plot,
            write_config, profile, posterior, corner_plot, as_json, plot_path, force) -> None:
    """Fit material parameters to measured curves DATA.csv ... (docs/identification.md).

    Each file holds amplitude-vs-voltage curves, resonance backbones or frequency sweeps
    (columns voltage_V, frequency_Hz, amplitude_mm, point_mm, optional curve, kind, mode).
    The result states which parameters the data determine individually and which only in
    combination.
    """
    check_outputs([write_config, plot_path, validation_plot, corner_plot], [*data, config, *validate_paths], force)
    if corner_plot is not None and posterior is None:
        raise PiezobeamError("--corner-plot needs --posterior STEPS")
    if manifest is not None:
        if data:
            raise PiezobeamError("give measurement files or --experiments, not both")
        unused = [o for o, v in (("--validate", validate_paths),
                                 ("--write-config", write_config), ("--loss", loss != "linear")) if v]
        if unused:
            raise PiezobeamError(f"{', '.join(unused)}: not available with --experiments (fit the experiments "
                                 "one at a time for them)")
        default = resolve_system(config, convention) if config is not None else None
        return _joint(manifest, names, separate, start_text, calibrate_frequency, starts, seed, convention,
                      as_json, plot_path, profile, default, posterior, corner_plot)
    if not data:
        raise PiezobeamError("no measurement files given (DATA.csv ..., or --experiments MANIFEST.toml)")
    if names is None:
        raise PiezobeamError("--fit: name the parameters to fit, e.g. --fit youngs_modulus_2,d31_2")
    fit_names = check_names(names)
    start = _starts(start_text)
    if calibrate_frequency and natural_frequency is not None:
        raise PiezobeamError("give either --calibrate-frequency or --natural-frequency, not both")
    system = resolve_system(config, convention)
    if point is not None:
        system.check_point(point, "--point")
    default_point = point if point is not None else system.measurement_point
    curves = read_measurements(*data, point=default_point)
    checks = [c for p in validate_paths for c in read_measurements(p, point=default_point)]
    check_points(system, [*curves, *checks])  # before the modal analysis and the fit
    with progress(starts, "fitting", enabled=not as_json) as advance:
        result = fit(system, curves, fit_names, material=material, start=start, loss=loss, f_scale=f_scale,
                     residuals=residuals, starts=starts, seed=seed, noise=noise,
                     calibrate_frequency=calibrate_frequency, natural_frequency_hz=natural_frequency,
                     progress=advance)
    validations = [result.validate(c) for c in checks]
    extra = _intervals(result, profile, posterior, corner_plot, seed)
    if write_config is not None:
        _write(write_config, lambda: write_config.write_text(dumps(result.system), encoding="utf-8"))
    if plot_path is not None:
        _write(plot_path, lambda: result.plot_overview().savefig(plot_path, dpi=150))
    if validation_plot is not None and validations:
        _write(validation_plot, lambda: _validation_figure(validations).savefig(validation_plot, dpi=150))
    if as_json:
        out = result.to_dict()
        out["validation"] = [{"curve": v.curve.name, "mode": v.mode, "points": len(v.curve),
                              "rms_relative_error": v.rms_relative_error} for v in validations]
        out.update({k: v.to_dict() for k, v in extra.items()})
        emit_json(out)
        return
    click.echo(explain(result))
    for v in validations:
        click.echo(f"validation: {v.curve.name} (mode {v.mode}, {len(v.curve)} points): "
                   f"rms relative error {100 * v.rms_relative_error:.2f} %")
    for value in extra.values():
        click.echo(explain(value))
    if write_config is not None:
        click.echo(f"fitted system written to {write_config}")


def _joint(manifest, names, separate, start_text, calibrate, starts, seed, convention, as_json, plot_path,
           profile=False, system=None, posterior=None, corner_plot=None):
    """``identify --experiments``: the joint fit of a manifest's experiments."""
    from ..identify.joint import fit_experiments
    from ..identify.manifest import read_manifest

    experiments, options = read_manifest(manifest, convention, system)
    shared = names or options.get("shared")
    if not shared:
        raise PiezobeamError(f"--fit: name the shared parameters (or give [fit] shared in {manifest})")
    separate = separate if separate is not None else options.get("separate", ())
    calibrate = calibrate or bool(options.get("calibrate_frequency", False))
    with busy("fitting the experiments"):
        result = fit_experiments(experiments, shared, separate, start=_starts(start_text, allow_labels=True),
                                 calibrate_frequency=calibrate, starts=starts, seed=seed)
    extra = _intervals(result, profile, posterior, corner_plot, seed)
    if plot_path is not None:
        _write(plot_path, lambda: result.plot().figure.savefig(plot_path, dpi=150))
    if as_json:
        emit_json({**result.to_dict(), **{k: v.to_dict() for k, v in extra.items()}})
        return
    click.echo(explain(result))
    for value in extra.values():
        click.echo(explain(value))


def _starts(text: str | None, option: str = "--start", allow_labels: bool = False) -> dict[str, float] | None:
    """``name=value,...`` -> dict of SI values (values may carry units); errors name ``option``.

    With ``allow_labels``, a name may carry an experiment (``alpha[one-sided]``)."""
    if not text:
        return None
    out = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            raise PiezobeamError(f"{option}: expected NAME=VALUE, got {item!r}")
        base, bracket, label = name.partition("[") if allow_labels else (name, "", "")
        base = base.strip()
        if bracket:
            if not label.rstrip().endswith("]"):
                raise PiezobeamError(f"{option}: expected NAME[EXPERIMENT]=VALUE, got {item.strip()!r}")
            name = f"{base}[{label.rstrip()[:-1].strip()}]"  # spaces around the brackets do not count
        check_names([base])
        try:
            out[name] = to_si(value.strip().strip("'\""), QUANTITIES[base][1])
        except ValueError as err:
            raise PiezobeamError(f"{option}: {name}: {err}") from None
    return out


def _intervals(result, profile, posterior, corner_plot, seed) -> dict:
    """Profile intervals and posterior samples asked for, by key (the JSON keys)."""
    out: dict[str, Any] = {}
    if profile:
        from ..identify import profile_intervals

        with busy("profiling"):
            out["profile"] = profile_intervals(result)
    if posterior is not None:
        from ..identify import sample_posterior

        with busy("sampling the posterior"):
            out["posterior"] = sample_posterior(result, steps=posterior, seed=seed)
        if corner_plot is not None:
            _write(corner_plot, lambda: out["posterior"].plot_corner().savefig(corner_plot, dpi=150))
    return out


def _write(path, write):
    """Run ``write()``; an OSError becomes a PiezobeamError naming ``path``."""
    try:
        write()
    except OSError as err:
        raise PiezobeamError(f"cannot write {path}: {err.strerror or err}") from None


def _validation_figure(validations):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(validations), 1, figsize=(6.4, 4 * len(validations)), squeeze=False)
    for v, ax in zip(validations, axes[:, 0]):
        v.plot(ax)
    fig.tight_layout()
    return fig
