"""``piezobeam modes``: exact natural frequencies and mode shapes (section 4.1)."""

from __future__ import annotations

import click

from .common import (
    busy,
    check_outputs,
    emit_json,
    hertz,
    json_option,
    plot_option,
    resolve_system,
    save_figure,
    system_argument,
)

__all__ = ["command"]


@click.command("modes")
@system_argument
@click.option("--count", "-n", type=click.IntRange(1, 1000), default=5, show_default=True,
              help="Number of modes (a positive integer; rigid-body modes included).")
@json_option
@plot_option
def command(file, count, as_json, plot_path, force) -> None:
    """Exact natural frequencies of system FILE (default: the paper's set-up).

    Short-circuited electrodes; the patched segments carry the composite stiffness.
    Rigid-body modes (free supports with allow_rigid_modes) come first, at 0 Hz.
    """
    from ..modal import exact_modes

    check_outputs([plot_path], [file], force)
    system = resolve_system(file)
    with busy("exact modes", enabled=not as_json):
        result = exact_modes(system, count)
    if not result.success:
        click.echo(f"warning: {result.message}", err=True)
    if plot_path is not None:
        save_figure(result.plot(), plot_path)
    if as_json:
        emit_json(result.to_dict() | {"system": str(file) if file is not None else "default"})
        return
    click.echo(f"{'mode':>4}  {'f (Hz)':>16}  {'omega (rad/s)':>16}")
    for k, (f, w) in enumerate(zip(result.frequencies_hz, result.omega), start=1):
        note = "  rigid-body" if k <= result.n_rigid else ""
        click.echo(f"{k:>4}  {hertz(f, 16)}  {hertz(w, 16)}{note}")
