"""Timing of the exact modal analysis against its targets (one core).

Run:  python benchmarks/bench_modes.py [--repeats N]

Prints the median wall time of ``exact_modes`` over N repeats (after a warm-up call that
loads or compiles the kernels) next to the target, and the ratio time / target
(below 1 meets it).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402

from piezobeam.modal import exact_modes  # noqa: E402
from piezobeam.system import Patch, default_system  # noqa: E402


def ten_patch_system():
    """The paper's beam with ten 25 mm patches, alternately on both faces and on the top face."""
    base = default_system()
    patches = tuple(
        Patch(start=0.010 + 0.039 * i, length=0.025, thickness=0.001, material="PIC151",
              faces="both" if i % 2 == 0 else "top")
        for i in range(10)
    )
    return replace(base, patches=patches)


CASES = [
    ("default set-up, 20 modes", default_system, 20, 0.020),
    ("10-patch beam, 30 modes", ten_patch_system, 30, 0.100),
]


def median_time(system, count: int, repeats: int) -> tuple[float, float, str]:
    start = time.perf_counter()
    result = exact_modes(system, count)
    first = time.perf_counter() - start
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        exact_modes(system, count)
        times.append(time.perf_counter() - start)
    return statistics.median(times), first, result.message


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args(argv)
    print(f"{'case':<28} {'median':>10} {'target':>9} {'ratio':>7}   first call   solver")
    for name, build, count, target in CASES:
        system = build()
        median, first, message = median_time(system, count, args.repeats)
        print(f"{name:<28} {median * 1e3:8.2f} ms {target * 1e3:6.0f} ms {median / target:7.2f}"
              f"   {first * 1e3:8.1f} ms   {message}")


if __name__ == "__main__":
    main()
