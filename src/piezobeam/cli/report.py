"""``piezobeam report``: the paper's study in one command (docs/report.md)."""

from __future__ import annotations

from pathlib import Path

import click
import matplotlib

from .common import progress, resolve_system, system_argument

matplotlib.use("Agg")

__all__ = ["command", "make_command"]


def make_command(steps=None) -> click.Command:
    """The ``report`` command running ``steps`` (default: the study's steps).

    Parameters
    ----------
    steps : sequence of piezobeam.report.Step, optional
        Run in this order instead of :func:`piezobeam.report.builtin_steps`.
    """
    chosen = None if steps is None else tuple(steps)

    @click.command("report")
    @system_argument
    @click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
                  help="Directory for report.html, figures/, data/, system.toml and summary.json.")
    @click.option("--quick", is_flag=True, help="Reduced grids and integration lengths (CI); every figure is drawn.")
    @click.option("--no-progress", is_flag=True, help="Do not show the progress bar.")
    @click.option("--force", is_flag=True, help="Replace an earlier report in DIR (never an input file).")
    @click.pass_context
    def command(ctx, file, out_dir, quick, no_progress, force) -> None:
        """Reproduce the paper's study for system FILE (default: the paper's set-up).

        Runs every step (linear modes, single-mode coefficients, amplitude vs voltage in both
        conventions, backbone, Ritz vs FE vs time integration, frequency responses, spectra,
        identification, mode-count convergence), writes DIR/report.html and the numbers
        behind it.  A failing step is reported and the others still run; the exit status is
        0 only if every step succeeded.  DIR is new, empty, or an earlier report (with
        --force); the report is written beside it and moved into place when complete.
        """
        from ..report import builtin_steps, run_report

        system = resolve_system(file)
        run = builtin_steps() if chosen is None else chosen
        with progress(len(run), "report", enabled=not no_progress) as advance:
            result = run_report(system, out_dir, quick=quick, progress=lambda record: advance(),
                                steps=run, overwrite=force, inputs=() if file is None else (file,))
        for record in result.records:
            mark = "ok    " if record.ok else "FAILED"
            click.echo(f"{mark} {record.index:2d}. {record.title} ({record.seconds:.1f} s)", err=True)
            if not record.ok:
                click.echo(f"       {record.error}", err=True)
        n_failed = len(result.failed)
        click.echo(f"{result.html} ({len(result.records) - n_failed}/{len(result.records)} steps ok, "
                   f"{result.seconds:.1f} s)")
        if n_failed:
            ctx.exit(1)

    return command


command = make_command()
