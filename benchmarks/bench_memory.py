"""Peak memory of ``piezobeam identify`` on large files and of a very long ``simulate``.

Run: ``python benchmarks/bench_memory.py [--rows 1000 10000 100000] [--limit-gb 4]``.

Each command runs in a fresh Python subprocess that calls the command line in-process and
then prints its own peak resident set size (``resource.getrusage(RUSAGE_SELF).ru_maxrss``);
the first line is the same subprocess doing nothing but importing piezobeam, the floor every
command pays.  The identify rows are synthetic amplitude-vs-voltage points of the paper's
set-up at 15.42 Hz with 1 % noise (``synthesize``), fitted for E_c^(2) and d31^(2) from one
start.  "per added row" is the growth of the peak from the previous line divided by the rows
added: constant when memory grows linearly with the rows, growing tenfold per decade when it
grows with their square (an n x n matrix: 10^5 rows would need 80 GB).

Each child runs under an address-space limit (``--limit-gb``, ``RLIMIT_AS``) so that a
command that would exhaust the machine fails instead; it is then reported as "over the
limit".  Nothing is asserted: the numbers are printed.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CHILD = """
import resource, sys
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
import piezobeam.cli.main as cli
argv = sys.argv[2:]
code = cli.main(argv) if argv else 0
print("PEAK_KB", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, "EXIT", code, file=sys.stderr)
"""


def peak(argv: list[str], limit_gb: float) -> tuple[float | None, float, str]:
    """(peak RSS in MB or None, wall seconds, last stderr line) of the CLI with ``argv``."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CHILD, str(int(limit_gb * 2**30)), *argv],
                          capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    for line in proc.stderr.splitlines():
        if line.startswith("PEAK_KB"):
            return int(line.split()[1]) / 1024, seconds, line
    tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
    return None, seconds, tail


def synthetic_file(path: Path, rows: int) -> Path:
    from piezobeam.identify import synthesize, write_csv
    from piezobeam.system import default_system

    curve = synthesize(default_system(), np.linspace(5, 100, rows), frequency_hz=15.42, noise=0.01, seed=1)
    write_csv(path, curve)
    return path


def main(rows=(1_000, 10_000, 100_000), limit_gb: float = 4.0) -> None:
    base, base_s, _ = peak([], limit_gb)
    print(f"{'command':<46} {'peak RSS MB':>12} {'above import':>13} {'per added row kB':>17} {'s':>6}")
    print(f"{'python -c import piezobeam':<46} {base:12.0f} {'':>13} {'':>17} {base_s:6.1f}")
    previous = None
    with tempfile.TemporaryDirectory() as tmp:
        for n in rows:
            path = synthetic_file(Path(tmp) / f"rows{n}.csv", n)
            mb, s, tail = peak(["identify", str(path), "--fit", "youngs_modulus_2,d31_2", "--starts", "1",
                                "--json"], limit_gb)
            label = f"identify, {n} rows"
            if mb is None:
                print(f"{label:<46} {'over the limit' if 'Memory' in tail else 'failed':>12}  {tail[:60]}")
                continue
            growth = "" if previous is None else f"{1024 * (mb - previous[1]) / (n - previous[0]):.3f}"
            print(f"{label:<46} {mb:12.0f} {mb - base:13.0f} {growth:>17} {s:6.1f}")
            previous = (n, mb)
    mb, s, tail = peak(["simulate", "--frequency", "15.4", "--voltage", "50", "--periods", "1000000000",
                        "--json"], limit_gb)
    label = "simulate --periods 1000000000"
    if mb is None:
        print(f"{label:<46} {'over the limit':>12}  ({limit_gb:g} GB address space; {tail[:60]})")
    else:
        print(f"{label:<46} {mb:12.0f} {mb - base:13.0f} {'':>17} {s:6.1f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--limit-gb", type=float, default=4.0)
    args = parser.parse_args()
    main(tuple(args.rows), args.limit_gb)
