"""Cases per second of a study: a plain serial loop against Dask with 1, 2 and all local workers.

Run with ``python benchmarks/bench_study.py [--cases N]``.  The study is a Latin hypercube
over the patch position and E_c^(2) with the natural frequencies and the FRF (peak and
jumps, 200 frequencies) per case -- the heaviest single-harmonic output.  Every Dask run
uses a fresh store, a cluster started (and warmed up) beforehand, the default batch size
unless stated, and is timed from submission to the last written batch.

The scheduler's overhead per case is (wall time x workers - the workers' compute time) /
cases: everything that is not computing a case -- scheduling, serialisation, the client
writing the store, idle workers at the end -- and its percentage is of the workers' compute
time per case.  "CPU share" is the workers' CPU time over (wall time x workers): below 1
when other processes take the cores, which no scheduler can hide; "CPU ms/case" is the
CPU time per case, which Dask should not raise.  Each figure is the best of ``REPEATS`` runs:
the machine may be shared.  Targets: two workers >= 1.8 x one worker; overhead < 5 % of the
work at the default batch size.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

STUDY = """
[design]
method = "lhs"
count = {cases}
seed = 1
[[inputs]]
path = "patches[0].start"
lower = "100 mm"
upper = "300 mm"
[[inputs]]
path = "materials.PIC151.youngs_modulus_2"
distribution = "normal"
cv = 0.2
[[outputs]]
kind = "modes"
count = 2
[[outputs]]
kind = "frf"
voltage = 50
points = 200
"""


REPEATS = 2


def _serial(study):
    from piezobeam.study.cases import evaluate_case

    best = (float("inf"), 0.0)
    for _ in range(REPEATS):
        t0, c0 = time.perf_counter(), time.process_time()
        for row in study.points():
            evaluate_case(study, row)
        best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
    return best


def _dask(study, workers, batch_size, root):
    import logging

    from distributed import Client, LocalCluster

    from piezobeam.study.cases import warm_up
    from piezobeam.study.execute import run_study
    from piezobeam.study.store import ResultStore

    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.run(warm_up)
        startup = time.perf_counter() - t0
        best = None
        for repeat in range(REPEATS):  # the best of a few: the machine is shared
            store = Path(root) / f"w{workers}-b{batch_size}-{repeat}.zarr"
            t1 = time.perf_counter()
            ResultStore.create(store, study, batch_size=batch_size)
            create = time.perf_counter() - t1
            t1 = time.perf_counter()
            run = run_study(study, store, client=client)
            wall = time.perf_counter() - t1
            shutil.rmtree(store)
            if best is None or wall < best[0]:
                best = (wall, run, startup, create)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=256)
    args = parser.parse_args()

    import distributed  # noqa: F401  (imports are paid once per process, not per study)
    import xarray  # noqa: F401

    from piezobeam.study import loads_study
    from piezobeam.study.cases import warm_up
    from piezobeam.study.execute import default_batch_size

    study = loads_study(STUDY.format(cases=args.cases))
    n = args.cases
    warm_up()
    serial, serial_cpu = _serial(study)
    per_case = serial / n
    cores = os.cpu_count() or 1
    print(f"study: {n} cases (modes + FRF of 200 frequencies), {per_case * 1e3:.1f} ms per case serially; "
          f"{cores} cores")
    print(f"{'run':32s} {'batch':>5s} {'wall s':>7s} {'cases/s':>8s} {'vs serial':>9s} {'vs 1 worker':>11s} "
          f"{'overhead/case':>13s} {'overhead %':>10s} {'CPU share':>9s} {'CPU ms/case':>11s}")
    print(f"{'plain serial loop':32s} {'-':>5s} {serial:7.2f} {n / serial:8.1f} {1.0:9.2f} {'':>11s} "
          f"{'':>13s} {'':>10s} {serial_cpu / serial:9.2f} {1e3 * serial_cpu / n:11.1f}")
    rates = {}
    configs = [(1, None), (2, None)] + ([(cores, None)] if cores > 2 else []) + [(1, 1), (1, 4)]
    with tempfile.TemporaryDirectory(prefix="bench-study-") as root:
        for workers, batch in configs:
            b = batch or default_batch_size(n, workers)
            wall, run, startup, create = _dask(study, workers, b, root)
            rate = n / wall
            if batch is None:
                rates.setdefault(workers, rate)
            overhead = (wall * workers - run.compute_seconds) / n
            work = run.compute_seconds / n
            label = f"Dask, {workers} worker{'s' if workers > 1 else ''}" + (" (all)" if workers == cores else "")
            ratio = f"{rate / rates[1]:11.2f}" if 1 in rates else ""
            print(f"{label:32s} {b:5d} {wall:7.2f} {rate:8.1f} {serial / wall:9.2f} {ratio} "
                  f"{overhead * 1e3:10.2f} ms {100 * overhead / work:9.1f} % "
                  f"{run.cpu_seconds / (wall * workers):9.2f} {1e3 * run.cpu_seconds / n:11.1f}   "
                  f"(cluster start {startup:.1f} s, store {create:.2f} s)")
    speedup = rates.get(2, float("nan")) / rates[1]
    print(f"two workers / one worker: {speedup:.2f} (target >= 1.8)")


if __name__ == "__main__":
    main()
