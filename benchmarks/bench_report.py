"""Time the report: the full study and the --quick run (target: full run under 2 minutes on one core).

Run with ``python benchmarks/bench_report.py`` (add ``--quick-only`` to skip the full run).
Pin to one core with ``taskset -c 0`` and OMP/OPENBLAS/NUMBA thread counts of 1 to
measure the single-core figure.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")

from piezobeam.report import run_report  # noqa: E402
from piezobeam.system import default_system  # noqa: E402


def _time(quick: bool) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        result = run_report(default_system(), out, quick=quick)
        seconds = time.perf_counter() - t0
    label = "quick" if quick else "full"
    print(f"{label:5s} report: {seconds:7.2f} s  ({len(result.records) - len(result.failed)}/"
          f"{len(result.records)} steps ok)")
    for r in result.records:
        print(f"    {r.index:2d}. {r.name:14s} {r.seconds:7.2f} s  {r.status}"
              + (f"  {r.error}" if not r.ok else ""))
    return seconds


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick-only", action="store_true", help="time only the --quick run")
    args = parser.parse_args(argv)
    _time(quick=True)
    if not args.quick_only:
        _time(quick=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
