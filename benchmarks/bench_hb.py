"""Time the single-harmonic balance: 10^4 (Omega, U0) points, target < 50 ms.

Run with ``python benchmarks/bench_hb.py``.  Prints the best and median of several runs for a
Duffing oscillator (cubic in A^2) and for one with the parametric term (degree 5), with the
companion eigenvalues on all cores and on one, next to a loop of ``np.roots``.
"""

from __future__ import annotations

import time

import numpy as np

from piezobeam.hb import SingleModeOscillator, balance_polynomial, harmonic_balance
from piezobeam.hb import roots as _roots

TARGET_MS = 50.0
POINTS = 10_000


def _time(func, repeats=15):
    func()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times), 1e3 * float(np.median(times))


def _np_roots_loop(osc, omega, voltage, count=1000):
    coeffs = balance_polynomial(osc, omega=omega[:count], voltage=voltage)
    t0 = time.perf_counter()
    for c in coeffs:
        np.roots(c[::-1])
    return 1e3 * (time.perf_counter() - t0) * len(omega) / count


def main():
    omega = np.linspace(0.5, 1.5, 100)[:, None]
    voltage = np.linspace(0.0, 0.1, 100)[None, :]
    cases = {
        "Duffing (g = 0, degree 3)": SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0),
        "parametric (g != 0, degree 5)": SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0, g=0.3),
    }
    print(f"harmonic_balance on {POINTS} points (target < {TARGET_MS:.0f} ms)")
    for name, osc in cases.items():
        best, median = _time(lambda osc=osc: harmonic_balance(osc, omega=omega, voltage=voltage))
        chunk = _roots._CHUNK
        _roots._CHUNK = 10 * POINTS  # one eigvals call: the single-core figure
        try:
            best1, median1 = _time(lambda osc=osc: harmonic_balance(osc, omega=omega, voltage=voltage))
        finally:
            _roots._CHUNK = chunk
        loop = _np_roots_loop(osc, np.broadcast_to(omega, (100, 100)).ravel(), 0.05)
        verdict = "ok" if median < TARGET_MS else "SLOW"
        print(f"  {name:31s} {best:6.1f} ms best, {median:6.1f} ms median [{verdict}]; "
              f"one core {best1:6.1f} / {median1:6.1f} ms; np.roots loop ~{loop:6.0f} ms")


if __name__ == "__main__":
    main()
