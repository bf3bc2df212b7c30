"""Running a study on Dask: batches of cases as tasks, each result written as it arrives.

By default a LocalCluster of worker processes on this machine (one single-threaded worker
per core); ``scheduler=ADDRESS`` uses a running cluster instead (``dask scheduler`` /
``dask worker``, docs/studies.md).  Workers keep their process, so the numerical kernels
are compiled (or loaded from numba's cache) once per worker, by a worker plugin that also
warms up workers that join or are restarted later.  The client writes every finished
batch into the store, so workers need no shared file system.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np

from ..results import ResultMixin, Status, json_value, new_axes
from .cases import evaluate_batch, warm_up
from .store import ResultStore

__all__ = ["StudyRun", "run_study", "default_batch_size", "DEFAULT_BATCH_SIZE"]

# Cases per batch unless told otherwise.  benchmarks/bench_study.py measures the scheduler's
# cost per batch (a few ms on a LocalCluster, with the store write); with at least ~10 ms
# per case 32 cases keep it at about 1 % of the work, while small studies still get several
# batches per worker.
DEFAULT_BATCH_SIZE = 32
_BATCHES_PER_WORKER = 4


@dataclass(frozen=True)
class StudyRun(ResultMixin):
    """What a run did.

    Attributes
    ----------
    store : str
        The results store's path.
    cases, batches, batch_size : int
    computed : int
        Batches computed by this run.
    already_done : int
        Batches found done in the store before the run.
    invalid : int
        Cases whose system is invalid (all batches written so far).
    failed : int
        Valid cases with at least one failed output.
    workers : int
        Worker threads used (0: computed in this process).
    seconds : float
        Wall time of the run, s.
    compute_seconds : float
        Time the workers spent computing this run's batches, s.
    cpu_seconds : float
        CPU time of the workers meanwhile, s (less than compute_seconds on shared cores).
    success : bool
        True when every batch is in the store.
    message : str
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when batches are missing from the store (property).
    counters : dict
        ``computed``: the batches this run evaluated.
    """

    store: str
    cases: int
    batches: int
    batch_size: int
    computed: int
    already_done: int
    invalid: int
    failed: int
    workers: int
    seconds: float
    compute_seconds: float
    cpu_seconds: float
    success: bool
    message: str

    _counters: ClassVar[tuple[str, ...]] = ("computed",)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict[str, Any]:
        """Every field, and ``status`` (docs/json.md, ``study --json``: ``run``)."""
        return json_value({**asdict(self), "status": self.status})

    def plot(self, ax: Any = None, variable: str | None = None) -> Any:
        """Histogram of an output ``variable`` of the store (default the first) over its valid
        computed cases, with the 5/50/95 % quantiles; returns the Axes.

        Raises
        ------
        ConfigError
            If the store is gone (ParameterError when it has no variable of that name).
        """
        from ..errors import ParameterError
        from .report import plot_histogram
        from .store import open_results

        ds = open_results(self.store)
        names = [str(v) for v in ds.data_vars if "output" in ds[v].attrs]
        name = names[0] if variable is None and names else variable
        if name not in names:
            raise ParameterError("variable", f"{name!r} is not an output variable of the store {self.store}; "
                                 f"it has {', '.join(names) or 'none'}")
        return plot_histogram(ds, name, ax=new_axes(ax))


def default_batch_size(cases: int, workers: int) -> int:
    """``DEFAULT_BATCH_SIZE``, smaller when the study is too small to give every worker several batches."""
    return max(1, min(DEFAULT_BATCH_SIZE, math.ceil(cases / (_BATCHES_PER_WORKER * max(workers, 1)))))


def _warm_up_plugin():
    """A worker plugin that warms up the kernels once in each worker process, when it starts."""
    from distributed import WorkerPlugin

    class WarmUp(WorkerPlugin):
        name = "piezobeam-study-warm-up"

        def setup(self, worker):
            warm_up()

    return WarmUp()


def _client(scheduler, workers):
    """A client of the given scheduler (once a worker has joined), or of a new LocalCluster."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler is not None:
        client = Client(scheduler)
        client.wait_for_workers(1)
        return client
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster)


def run_study(study, store, *, scheduler=None, workers=None, batch_size=None, restart=False,
              progress=None, client=None) -> StudyRun:
    """Compute every case of ``study`` that ``store`` does not hold yet.

    Parameters
    ----------
    study : Study
    store : str or Path
        The Zarr store (created if missing; continued if it holds this study).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    workers : int, optional
        Worker processes of the local cluster (default: one per core); 0 computes in this
        process without Dask.
    batch_size : int, optional
        Cases per task and per chunk, for a new store (default: :func:`default_batch_size`).
    restart : bool
        Discard a store written by another study instead of refusing it.
    progress : callable, optional
        ``progress(cases_done, cases_total)``, called after every written batch.
    client : distributed.Client, optional
        Use this client (tests, notebooks); neither started nor closed here.

    Returns
    -------
    StudyRun

    Raises
    ------
    ConfigError
        For a store of another study (unless ``restart``).
    """
    t0 = time.perf_counter()
    existing = ResultStore.existing(store, study, restart=restart)
    if existing is not None and not existing.missing():
        return _summary(existing, 0, existing.batches, 0, time.perf_counter() - t0, (0.0, 0.0))
    serial = workers == 0 and client is None and scheduler is None
    owned = client is None and not serial
    if owned:
        client = _client(scheduler, workers)
    threads = 0 if serial else max(1, sum(client.nthreads().values()))
    try:
        res = existing or ResultStore.create(store, study, batch_size=batch_size or default_batch_size(
            len(study.points()), threads))
        missing = res.missing()
        before = res.batches - len(missing)
        report = _Counter(res, missing, progress)
        compute = _serial(study, res, missing, report) if serial else _on_dask(
            client, study, res, missing, report, threads)
        return _summary(res, len(missing), before, threads, time.perf_counter() - t0, compute)
    finally:
        if owned:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()


def _serial(study, store, missing, report):
    points, seconds = study.points(), np.zeros(2)
    for b in missing:
        lo, hi = store.bounds(b)
        result = evaluate_batch(study, lo, points[lo:hi])
        store.write(b, result)
        seconds += (result.seconds, result.cpu_seconds)
        report(hi - lo)
    return seconds


class _Counter:
    """Counts written cases and passes them on to the progress callback."""

    def __init__(self, store, missing, progress):
        self.total = store.cases
        self.done = store.cases - sum(hi - lo for lo, hi in map(store.bounds, missing))
        self._progress = progress or (lambda done, total: None)
        self._progress(self.done, self.total)

    def __call__(self, cases: int) -> None:
        self.done += cases
        self._progress(self.done, self.total)


def _on_dask(client, study, store, missing, report, threads):
    from distributed import KilledWorker, as_completed

    from ..errors import SolverError

    client.register_plugin(_warm_up_plugin())
    points, seconds = study.points(), np.zeros(2)
    queue = list(reversed(missing))
    window = max(2 * threads, 4)  # tasks in flight: enough to keep workers busy, bounded memory
    batch_of = {}

    def submit():
        b = queue.pop()
        lo, hi = store.bounds(b)
        future = client.submit(evaluate_batch, study, lo, points[lo:hi], pure=False,
                               key=f"study-{study.fingerprint[:12]}-{b}")
        batch_of[future.key] = b
        return future

    pending = as_completed([submit() for _ in range(min(window, len(queue)))])
    for future in pending:
        try:
            result = future.result()
        except KilledWorker:
            raise SolverError(f"batch {batch_of[future.key]} (cases {store.bounds(batch_of[future.key])}) killed "
                              f"the workers running it repeatedly; the finished batches are in {store.path}, "
                              "rerun to retry the rest") from None
        store.write(batch_of.pop(future.key), result)
        seconds += (result.seconds, result.cpu_seconds)
        report(len(result.invalid))
        if queue:
            pending.add(submit())
    return seconds


def _summary(store, computed, before, threads, seconds, compute) -> StudyRun:
    invalid, failed = store.counts()
    missing = len(store.missing())
    return StudyRun(store=str(store.path), cases=store.cases, batches=store.batches, batch_size=store.batch_size,
                    computed=computed, already_done=before, invalid=invalid, failed=failed, workers=threads,
                    seconds=seconds, compute_seconds=float(compute[0]), cpu_seconds=float(compute[1]),
                    success=missing == 0,
                    message="complete" if missing == 0 else f"{missing} batch(es) missing")
