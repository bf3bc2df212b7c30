"""Running the study: every step in turn, each isolated from the others' failures.

Output layout of ``out_dir``::

    report.html          self-contained report (inline CSS, embedded figures)
    summary.json         per-step status, timings, key numbers, errors
    system.toml          the resolved configuration (piezobeam.system.dumps)
    data/<step>.json     every number behind the step's figure
    data/<step>.csv      the step's main table
    figures/<step>.png   the figure, raster
    figures/<step>.svg   the figure, vector
"""

from __future__ import annotations

import shutil
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..results import ResultMixin, Status, json_value, new_axes
from ..system import PiezoBeam, dumps
from .context import Context, Settings
from .files import publish, staging, write_csv, write_figure, write_json
from .html import render_report, render_sentence
from .registry import Step, StepOutput, builtin_steps, steps_by_name

__all__ = ["run_report", "ReportResult", "StepRecord"]

TITLE = "piezobeam report: non-linear piezo-beam study"


@dataclass
class StepRecord:
    """The outcome of one step.

    Attributes
    ----------
    name, title, paper : str
    index : int
        1-based position in the report.
    status : {'ok', 'failed'}
    seconds : float
        Wall-clock time of the step (computation and files).
    output : StepOutput or None
        None when the step failed.
    error : str
        ``"ExceptionType: message"`` of a failed step, else empty.
    traceback : str
        The full traceback of a failed step (also in ``summary.json``).
    files : dict of str to Path
        ``json``, ``csv``, ``png``, ``svg`` as written.
    """

    name: str
    title: str
    paper: str
    index: int
    status: str = "ok"
    seconds: float = 0.0
    output: StepOutput | None = None
    error: str = ""
    traceback: str = ""
    files: dict[str, Path] = field(default_factory=dict)
    root: Path | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def png(self) -> Path | None:
        return self.files.get("png")

    def relative_files(self) -> list[str]:
        root = self.root if self.root is not None else Path()
        return [p.relative_to(root).as_posix() for p in self.files.values()]

    def summary(self) -> dict:
        out = {"index": self.index, "title": self.title, "paper": self.paper, "status": self.status,
               "seconds": round(self.seconds, 4), "keys": self.output.keys if self.output else {},
               "files": self.relative_files()}
        if not self.ok:
            out["error"] = self.error
            out["traceback"] = self.traceback
        return out


@dataclass(frozen=True, eq=False)
class ReportResult(ResultMixin):
    """What :func:`run_report` produced.

    Attributes
    ----------
    out_dir : Path
    records : list of StepRecord
        In report order.
    html, summary, system_file : Path
    seconds : float
        Wall-clock time of the whole report.
    success : bool
        Every step succeeded (``ok``; property).
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when a step failed (property; its ``error`` says how).
    message : str
        How many steps succeeded, and which failed (property).
    counters : dict
        ``n_steps`` and ``n_failed``, as in ``summary.json``.
    """

    out_dir: Path
    records: list[StepRecord]
    html: Path
    summary: Path
    system_file: Path
    seconds: float

    @property
    def ok(self) -> bool:
        """True when every step succeeded."""
        return all(r.ok for r in self.records)

    @property
    def exit_code(self) -> int:
        """0 when every step succeeded, 1 otherwise."""
        return 0 if self.ok else 1

    @property
    def statuses(self) -> dict[str, str]:
        return {r.name: r.status for r in self.records}

    @property
    def failed(self) -> list[StepRecord]:
        return [r for r in self.records if not r.ok]

    @property
    def success(self) -> bool:
        return self.ok

    @property
    def status(self) -> Status:
        return Status.of(self.ok, Status.NOT_CONVERGED)

    @property
    def message(self) -> str:
        ok = f"{len(self.records) - len(self.failed)}/{len(self.records)} steps ok"
        return ok + "".join(f"; {r.name} failed: {r.error}" for r in self.failed)

    @property
    def counters(self) -> dict[str, int]:
        """The steps run and the steps that failed."""
        return {"n_steps": len(self.records), "n_failed": len(self.failed)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: how the report ended, its files, and per step what ``summary.json`` holds."""
        return json_value({**self._core(), **self.counters, "out_dir": str(self.out_dir), "html": str(self.html),
                           "summary": str(self.summary), "system_file": str(self.system_file),
                           "seconds": self.seconds, "steps": {r.name: r.summary() for r in self.records}})

    def plot(self, ax: Any = None) -> Any:
        """Wall-clock time of every step, failed steps in red; returns the Axes."""
        ax = new_axes(ax, (6.4, 0.6 + 0.25 * len(self.records)))
        y = range(len(self.records))
        ax.barh(y, [r.seconds for r in self.records], color=["C0" if r.ok else "C3" for r in self.records])
        ax.set_yticks(list(y), [f"{r.index}. {r.name}" + ("" if r.ok else " (failed)") for r in self.records],
                      fontsize="small")
        ax.invert_yaxis()
        ax.set_xlabel("wall-clock time (s)")
        return ax


def run_report(system: PiezoBeam, out_dir, quick: bool = False,
               progress: Callable[[StepRecord], None] | None = None,
               steps: Sequence[Step] | None = None, settings: Settings | None = None, *,
               overwrite: bool = False, inputs: Sequence = ()) -> ReportResult:
    """Reproduce the paper's study for ``system`` and write the report into ``out_dir``.

    Parameters
    ----------
    system : PiezoBeam
        The set-up studied, e.g. :func:`piezobeam.system.default_system`.
    out_dir : str or Path
        A new or empty folder, or one holding an earlier report (replaced only with
        ``overwrite``).  The report is written to a temporary folder beside it and moved
        into place when complete, so that a reader sees either the old report or the new
        one, never a mixture; an interrupted run leaves ``out_dir`` as it was.
    quick : bool
        Reduced grids and integration lengths (CI); every figure is still drawn.
    progress : callable, optional
        Called as ``progress(record)`` after each step.
    steps : sequence of Step, optional
        The steps to run, in this order (default: the study's steps,
        :func:`~piezobeam.report.builtin_steps`).
    settings : Settings, optional
        Overrides the grids chosen by ``quick``.
    overwrite : bool
        Replace an earlier report in ``out_dir``.
    inputs : sequence of path
        Files the report was made from (the system file); ``out_dir`` may not hold them.

    Returns
    -------
    ReportResult
        ``result.exit_code`` is 0 only if every step succeeded.

    Raises
    ------
    TypeError, ValueError
        For ``steps`` holding something other than a Step, or two steps of one name.
    PiezobeamError
        For an ``out_dir`` that holds an input, files that are not a report, or an earlier
        report without ``overwrite``.

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> result = run_report(default_system(), "out", quick=True)   # doctest: +SKIP
    >>> result.statuses["modes"]                                   # doctest: +SKIP
    'ok'
    """
    start = time.perf_counter()
    steps = builtin_steps() if steps is None else tuple(steps_by_name(steps).values())
    final = Path(out_dir)
    root = staging(final, overwrite, inputs)
    try:
        for sub in ("data", "figures"):
            (root / sub).mkdir()
        system_text = dumps(system)
        (root / "system.toml").write_text(system_text, encoding="utf-8")
        ctx = Context(system, settings or Settings.choose(quick))
        records = []
        for index, step in enumerate(steps, start=1):
            record = _run_step(step, index, ctx, root)
            records.append(record)
            if progress is not None:
                progress(record)
        (root / "report.html").write_text(render_report(records, system_text, TITLE, ctx.settings.quick),
                                          encoding="utf-8")
        seconds = time.perf_counter() - start
        write_json(root / "summary.json", _summary(records, system, ctx.settings, seconds))
        publish(root, final)
    except BaseException:
        shutil.rmtree(root, ignore_errors=True)
        raise
    for record in records:
        record.files = {k: final / p.relative_to(root) for k, p in record.files.items()}
        record.root = final
    return ReportResult(final, records, final / "report.html", final / "summary.json",
                        final / "system.toml", seconds)


def _run_step(step: Step, index: int, ctx: Context, root: Path) -> StepRecord:
    record = StepRecord(step.name, step.title, step.paper, index, root=root)
    _remove_stale(root, step.name)
    t0 = time.perf_counter()
    try:
        output = step(ctx)
        render_sentence(step.name, output.sentence, output.keys, output.key_formats)
        record.files = _write_outputs(root, step, output)
        record.output = output
    except Exception as err:  # noqa: BLE001 - a failing step must not stop the report
        record.status = "failed"
        record.error = f"{type(err).__name__}: {err}"
        record.traceback = traceback.format_exc()
        _remove_stale(root, step.name)
        record.files = {}
    finally:
        record.seconds = time.perf_counter() - t0
    return record


def _write_outputs(root: Path, step: Step, output: StepOutput) -> dict[str, Path]:
    files = {}
    payload = {"step": step.name, "title": step.title, "paper": step.paper,
               "sentence": output.sentence, "keys": output.keys, "data": output.data}
    files["json"] = write_json(root / "data" / f"{step.name}.json", payload)
    columns = output.table.columns if output.table is not None else {
        "key": list(output.keys), "value": list(output.keys.values())}
    files["csv"] = write_csv(root / "data" / f"{step.name}.csv", columns)
    if output.figure is not None:
        files["png"], files["svg"] = write_figure(output.figure, root / "figures" / step.name)
        _close(output.figure)
    return files


def _close(figure) -> None:
    """Release a figure that pyplot manages (figures drawn by :mod:`.figures` are not)."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(figure)


def _remove_stale(root: Path, name: str) -> None:
    for path in (root / "data" / f"{name}.json", root / "data" / f"{name}.csv",
                 root / "figures" / f"{name}.png", root / "figures" / f"{name}.svg"):
        path.unlink(missing_ok=True)


def _summary(records, system: PiezoBeam, settings: Settings, seconds: float) -> dict:
    return {
        "title": TITLE,
        "ok": all(r.ok for r in records),
        "quick": settings.quick,
        "convention": system.convention,
        "seconds": round(seconds, 4),
        "n_steps": len(records),
        "n_failed": sum(not r.ok for r in records),
        "steps": {r.name: r.summary() for r in records},
    }
