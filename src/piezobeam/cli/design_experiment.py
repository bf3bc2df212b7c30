"""``piezobeam design-experiment``: which candidate experiment determines which parameter."""

from __future__ import annotations

from pathlib import Path

import click

from ..identify import explain
from ..identify.design import design_experiment, read_candidates
from ..identify.parameters import check_names
from .common import (
    busy,
    check_outputs,
    emit_json,
    finite_float,
    json_option,
    plot_option,
    resolve_system,
    save_figure,
    system_argument,
)
from .identify import _starts

__all__ = ["command"]


@click.command("design-experiment")
@system_argument
@click.option("--fit", "names", required=True, multiple=True, metavar="NAME",
              help="Parameter to determine (repeat, or comma-separated): youngs_modulus_1, d31_1, ...")
@click.option("--noise", type=finite_float(minimum=0), default=0.01, show_default=True, metavar="SIGMA",
              help="Relative standard deviation of a recorded harmonic component (0.01 = 1 %).")
@click.option("--noise-floor", type=finite_float(minimum=0), default=1e-8, show_default=True, metavar="M",
              help="Absolute standard deviation of a recorded harmonic component, m.")
@click.option("--candidates", "candidates_path", type=click.Path(dir_okay=False, path_type=Path),
              help="TOML file of [[candidate]] tables (docs/identification.md); default: layouts x records.")
@click.option("--at", "at_text", metavar="P=V,...",
              help="Nominal values replacing the system's, e.g. \"d31_1=2e-7,youngs_modulus_1=6.7e13 Pa\".")
@click.option("--harmonics", type=click.IntRange(3, 25), default=3, show_default=True,
              help="Harmonics of the multi-harmonic balance.")
@click.option("--material", help="Material whose parameters are meant (default: the only piezo material).")
@click.option("--convention", type=click.Choice(["consistent", "paper"]),
              help="Override the system file's convention.")
@json_option
@plot_option
def command(file, names, noise, noise_floor, candidates_path, at_text, harmonics, material, convention, as_json,
            plot_path, force) -> None:
    """Rank candidate experiments on the system FILE by the expected standard errors of NAMEs.

    The Fisher information J^T J / sigma^2 at the system's parameters, J from the
    multi-harmonic balance of each candidate's layout, point, voltages, frequencies and
    recorded harmonics.
    """
    check_outputs([plot_path] if plot_path else [], [file] + ([candidates_path] if candidates_path else []), force)
    parsed = check_names(",".join(names))
    system = resolve_system(file, convention)
    candidates = None if candidates_path is None else read_candidates(candidates_path)
    with busy("ranking candidate experiments", enabled=not as_json):
        result = design_experiment(system, parsed, candidates=candidates, noise=noise, noise_floor=noise_floor,
                                   nominal=_starts(at_text, "--at"), material=material, harmonics=harmonics)
    if as_json:
        emit_json(result.to_dict())
    else:
        click.echo(explain(result))
    if plot_path:
        save_figure(result.plot().figure, plot_path)
        if not as_json:
            click.echo(f"plot written to {plot_path}")
    if not result.success:
        raise click.exceptions.Exit(1)
