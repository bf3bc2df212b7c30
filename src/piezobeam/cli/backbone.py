"""``piezobeam backbone``: the free, undamped periodic motions of a mode (nonlinear normal mode)."""

from __future__ import annotations

import click

from ..hb.mode import MAX_MODE
from .common import busy, check_outputs, emit_json, json_option, plot_option, quantity, save_figure, system_argument
from .steady import (
    DEFAULT_HARMONICS,
    harmonics_option,
    model_options,
    path_json,
    print_path,
    require_points,
    steady_setup,
    warn_if_ended_early,
)

__all__ = ["command"]


@click.command("backbone")
@system_argument
@click.option("--mode", type=click.IntRange(1, MAX_MODE), default=1, show_default=True,
              help="Mode number K (1-based, ascending linear frequency) whose backbone is continued.")
@click.option("--amplitude-max", "amplitude_max", type=quantity("length", minimum=0, strictly=True),
              required=True, help="Harmonic-1 amplitude at the point where the backbone ends, m ('5 mm').")
@harmonics_option(default=DEFAULT_HARMONICS,
                  text="Harmonics 0..H of the balance, or 'auto'.  [default: 5]")
@click.option("--point", type=quantity("length"), default=None,
              help="Reporting point x, m or with a unit ('370 mm'); default: the system's.")
@click.option("--convention", type=click.Choice(["consistent", "paper"]), default=None,
              help="Read the non-linear parameters under this convention (default: the file's).")
@model_options
@json_option
@plot_option
def command(file, mode, amplitude_max, harmonics, point, convention, modes, fem, elements, as_json, plot_path,
            force) -> None:
    """Backbone of mode K: free undamped periodic motions, continued in amplitude.

    FILE is a system file (default: the paper's set-up; the single-mode equation (26) of mode
    K, or with --modes N / --fem the coupled models) or a reduced-model file.  Prints the
    free-vibration frequency against the harmonic-1 amplitude at the point.
    """
    from ..mhb import backbone

    check_outputs([plot_path], [file], force)
    setup = steady_setup(file, mode=mode, modes=modes, fem=fem, elements=elements, point=point,
                         convention=convention)
    model_mode = 0 if setup.kind == "mode" else setup.mode
    with busy("backbone", enabled=not as_json):
        path = backbone(setup.model, mode=model_mode, harmonics=harmonics, amplitude_max=amplitude_max)
    require_points(path)
    if plot_path is not None:
        save_figure(path.plot(), plot_path)
    if as_json:
        emit_json(path_json(path, setup) | {"amplitude_max_m": amplitude_max})
        return
    print_path(path, setup)
    click.echo(f"linear {path.frequency_hz[0]:.6g} Hz -> {path.frequency_hz[-1]:.6g} Hz at "
               f"{path.amplitude_m[-1]:.5e} m")
    warn_if_ended_early(path)
