"""``piezobeam study``: a design or uncertainty study on Dask, results in a Zarr store."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from ..errors import PiezobeamError
from .common import emit_json, json_option

__all__ = ["command"]


@contextmanager
def _progress(enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar (cases, rate, time left) on stderr; yields ``update(done, total)``."""
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("cases", total=None, rate="")

        def update(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)
            speed = bar.tasks[0].speed
            bar.update(task, rate=f"{speed:.3g} cases/s" if speed else "")

        yield update


@click.command("study")
@click.argument("study_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--store", type=click.Path(path_type=Path), default=None,
              help="Zarr store of the results; default: the study file with suffix .zarr.")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="A running Dask scheduler (tcp://host:8786); default: a local cluster.")
@click.option("--workers", type=click.IntRange(0), default=None,
              help="Worker processes of the local cluster (default: one per core; 0: no Dask).")
@click.option("--batch-size", type=click.IntRange(1), default=None,
              help="Cases per task and per chunk of a new store (default: 32, fewer for small studies).")
@click.option("--restart", is_flag=True, help="Discard a store written by another study and start over.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Write maps, histograms, quantiles, Sobol indices and the best case into DIR.")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@json_option
def command(study_file, store, scheduler, workers, batch_size, restart, report_dir, no_progress, as_json) -> None:
    """Run the study in STUDY_FILE (docs/studies.md): every case not yet in the store.

    Rerunning the same command continues an interrupted run; a store written by another
    study is refused unless --restart is given.
    """
    from ..study import load_study
    from ..study.execute import run_study
    from ..study.report import write_report

    if scheduler is not None and workers is not None:
        raise PiezobeamError("--workers: applies to the local cluster, not to one given by --scheduler")
    study = load_study(study_file)
    if report_dir is not None:  # check [report] before hours of computing
        from ..study.analysis import objective_of
        from ..study.report import map_pairs

        objective_of(study, list(study.variables()))
        map_pairs(study)
    store = store if store is not None else study_file.with_suffix(".zarr")
    with _progress(not (no_progress or as_json)) as update:
        run = run_study(study, store, scheduler=scheduler, workers=workers, batch_size=batch_size,
                        restart=restart, progress=update)
    summary: dict | None = None
    if report_dir is not None:
        summary = write_report(study, run_dataset(run), report_dir)
    if as_json:
        emit_json({"run": run.to_dict(), "report": summary})
        return
    click.echo(f"{run.store}: {run.cases} cases in {run.batches} batches of {run.batch_size}; "
               f"{run.computed} batch(es) computed now, {run.already_done} already done; "
               f"{run.invalid} invalid case(s), {run.failed} with a failed output; {run.seconds:.1f} s")
    if summary is not None:
        click.echo(f"report: {report_dir / 'summary.md'} and {len(summary['figures'])} figure(s)")
        best = summary.get("best")
        if best is not None:
            click.echo("best case " + str(best["case"]) + ": " +
                       ", ".join(f"{k} = {v:.6g}" for k, v in best["inputs"].items()))


def run_dataset(run: Any) -> Any:
    from ..study.store import open_results

    return open_results(run.store)
