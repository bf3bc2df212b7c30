"""The PIC 181 rod at 30 V: sweep up and down by continuation against time integration.

Continuation: one multi-harmonic-balance path through the band (H = 5), Hill stability, folds
located on the balance; the jump frequencies are the folds.  A second, untimed continuation with
H = 9 and a ten times smaller first step and tolerance is the reference both sides are measured
against (the time integration solves the equations without a harmonic truncation).

Time integration (DOP853 on the same Ritz model): each jump is bracketed and then bisected to
``--accuracy`` Hz (the printed error is the bracket's midpoint against the reference).  A trial
integrates at one frequency from the state the sweep had at the last frequency where it stayed
on the branch, in chunks of 500 periods, and counts as a jump as soon as the amplitude has
changed by more than a factor 1.5 from that branch (as the experimenter sees it), as staying
when ``--periods`` periods passed without.  The time integration is given a head start it would
not have in a laboratory: the bracket (``--window`` Hz either side of a point ``--offset`` Hz
from the fold) and its first state come from the continuation, so it spends nothing on the rest
of the band; its cost is a lower bound of a stepped sweep's.  Printed, not asserted.

Usage: python benchmarks/bench_rod.py [--modes 1] [--accuracy 1] [--window 8] [--periods 5000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from piezobeam.mhb import refine_state
from piezobeam.mhb.balance import Balance
from piezobeam.rod import preset, rod_ritz
from piezobeam.rod.sweep import integrate, sweep

BAND = (78090.0, 78876.0)


def _state(coefficients, frequency_hz):
    """(q, q') at t = 0 of harmonic coefficients (2H+1, n)."""
    Q = coefficients
    k = np.arange(1, (len(Q) - 1) // 2 + 1)[:, None]
    return np.concatenate([Q[0] + Q[1::2].sum(axis=0), 2 * np.pi * frequency_hz * (k * Q[2::2]).sum(axis=0)])


def _branch_state(model, res, frequency_hz, direction, voltage):
    """The continuation's state at ``frequency_hz`` on the branch the sweep is on (the time
    integration's head start), Newton-corrected there."""
    p, idx = res.path, (res.up_index if direction == "up" else res.down_index)
    i = idx[np.argmin(np.abs(p.frequency_hz[idx] - frequency_hz))]
    b = Balance(model, p.harmonics)
    x, _ = refine_state(b, p.coefficients[i].ravel(), omega=2 * np.pi * frequency_hz, voltage=voltage)
    return _state(b.coefficients(x), frequency_hz), float(np.hypot(*b.output_coefficients(x)[1:3]))


class Bisection:
    """Where a sweep in one direction leaves its branch, by time integration."""

    def __init__(self, model, voltage, periods, rtol):
        self.model, self.voltage, self.periods, self.rtol = model, voltage, periods, rtol
        self.nfev = self.trials = self.periods_run = 0

    def trial(self, frequency_hz, state, amplitude, chunk=500):
        """Integrate up to ``periods`` periods in chunks; stop at the first chunk that has left the branch."""
        self.trials += 1
        done = 0
        while done < self.periods:
            n = min(chunk, self.periods - done)    # whole periods: the forcing's phase carries over
            run = integrate(self.model, frequency_hz=frequency_hz, voltage=self.voltage, state=state,
                            periods=n, rtol=self.rtol)
            self.nfev, self.periods_run, done, state = self.nfev + run.nfev, self.periods_run + n, done + n, run.state
            if abs(np.log(run.amplitude_m / amplitude)) > np.log(1.5):
                return True, run
        return False, run

    def locate(self, on, off, state, amplitude, accuracy):
        """(on, off) bracket of the jump, ``on`` the side the branch still exists, |off - on| <= 2 accuracy."""
        jumped, run = self.trial(on, state, amplitude)
        if jumped:
            raise RuntimeError(f"the sweep jumped already at {on} Hz: widen --window")
        state, amplitude = run.state, run.amplitude_m
        if not self.trial(off, state, amplitude)[0]:
            raise RuntimeError(f"no jump by {off} Hz within {self.periods} periods: widen --window")
        while abs(off - on) > 2 * accuracy:
            mid = 0.5 * (on + off)
            jumped, run = self.trial(mid, state, amplitude)
            if jumped:
                off = mid
            else:
                on, state, amplitude = mid, run.state, run.amplitude_m
        return on, off


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, default=1)
    ap.add_argument("--voltage", type=float, default=30.0)
    ap.add_argument("--accuracy", type=float, default=1.0, help="half-width of the time integration's bracket, Hz")
    ap.add_argument("--window", type=float, default=8.0, help="initial bracket: the fold +- this, Hz")
    ap.add_argument("--offset", type=float, default=0.37,
                    help="the bracket's centre lies this far from the fold (no trial lands on the answer), Hz")
    ap.add_argument("--periods", type=int, default=5000, help="excitation periods per trial (at most)")
    ap.add_argument("--rtol", type=float, default=1e-7, help="DOP853 relative tolerance")
    args = ap.parse_args()
    rod = preset("pic181-rod")
    model = rod_ritz(rod, n=args.modes)

    t0, c0 = time.perf_counter(), time.process_time()
    res = sweep(rod, voltage=args.voltage, band_hz=BAND, model=model, harmonics=5)
    t_hb, c_hb = time.perf_counter() - t0, time.process_time() - c0
    ref = sweep(rod, voltage=args.voltage, band_hz=BAND, model=model, harmonics=9, step=0.002, tolerance=1e-11)
    folds = {"up": res.jump_up_hz, "down": res.jump_down_hz}
    reference = {"up": ref.jump_up_hz, "down": ref.jump_down_hz}

    t0, c0 = time.perf_counter(), time.process_time()
    ti = Bisection(model, args.voltage, args.periods, args.rtol)
    found = {}
    for name, sign in (("up", 1.0), ("down", -1.0)):
        centre = folds[name] + args.offset
        on = centre - sign * args.window
        state, amplitude = _branch_state(model, res, on, name, args.voltage)
        found[name] = ti.locate(on, centre + sign * args.window, state, amplitude, args.accuracy)
    t_ti, c_ti = time.perf_counter() - t0, time.process_time() - c0

    decay = 2 * rod.material.quality_factor / (2 * np.pi * folds["up"])
    print(f"PIC 181 rod, {args.modes} Ritz mode(s), {args.voltage:g} V, band {BAND[0]:g}-{BAND[1]:g} Hz")
    print(f"{'':28s}{'continuation (H = 5)':>26s}{'time integration (DOP853)':>32s}")
    for name in ("up", "down"):
        on, off = found[name]
        mid = 0.5 * (on + off)
        print(f"{'jump ' + name + ' (Hz)':28s}{folds[name]:>26.4f}{mid:>24.2f} +- {abs(off - on) / 2:.2f}")
        inside = "contains it" if min(on, off) <= reference[name] <= max(on, off) else "misses it"
        print(f"{'  error vs reference (Hz)':28s}{folds[name] - reference[name]:>+26.1e}"
              f"{mid - reference[name]:>+21.2f} ({inside})")
    print(f"{'what':28s}{f'{res.path.steps} steps, whole band':>26s}"
          f"{f'{ti.trials} trials, {ti.periods_run} periods':>32s}")
    print(f"{'model evaluations':28s}{res.path.nfev:>26d}{ti.nfev:>32d}")
    print(f"{'CPU (s)':28s}{c_hb:>26.3f}{c_ti:>32.1f}")
    print(f"{'wall (s)':28s}{t_hb:>26.3f}{t_ti:>32.1f}")
    print(f"ratio time integration / continuation: CPU {c_ti / c_hb:.0f}x, wall {t_ti / t_hb:.0f}x")
    print(f"(trials of {args.periods} periods = {args.periods / (decay * folds['up']):.1f} decay times 2 Qm / omega; "
          f"the time integration covered 2 x {2 * args.window:g} Hz of the {BAND[1] - BAND[0]:g} Hz band, "
          f"started on the branch from the continuation)")


if __name__ == "__main__":
    main()
