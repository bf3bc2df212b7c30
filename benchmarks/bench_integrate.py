"""Time integration: compiled batched RK4 against a plain scipy ``solve_ivp`` call.

Run ``python benchmarks/bench_integrate.py``.  Prints, in one run,

1. a one-mode model integrated over 500 excitation periods at its first natural
   frequency, by ``piezobeam.integrate.simulate`` and by ``scipy.integrate.solve_ivp``
   (RK45, rtol 1e-9) on the same equation (26): wall time of each, their ratio and the
   relative difference of the fundamental amplitude over the last period;
2. a 100-voltage steady-state batch (0..100 V, each run until settled) of a 4-mode model.

The model is the default system's (the paper's set-up) when ``reduced_model`` can build
it, else the synthetic ``piezobeam.integrate.examples.beam_like`` model of the same
magnitude; the output says which.  Numba compile (or cache load) time is measured on a
first call and printed separately; the timings exclude it.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from piezobeam.integrate import harmonic_balance_start, simulate

PERIODS = 500
VOLTAGE = 50.0


def models():
    """(one-mode model, four-mode model, output point, description)."""
    try:
        from piezobeam.rom import reduced_model
        from piezobeam.system import default_system

        system = default_system()
        four = reduced_model(system, modes=range(4))
        return four.restrict([0]), four, system.default_point, "default system (paper set-up), paper convention"
    except Exception as err:  # the modal analysis may be unavailable in a partial checkout
        from piezobeam.integrate.examples import beam_like

        reason = f"{type(err).__name__}: {err}"[:100]
        return beam_like(1), beam_like(4), 0.37, f"synthetic beam_like model (reduced_model unavailable: {reason})"


def first_frequency(model) -> float:
    lam = np.linalg.eigvals(np.linalg.solve(model.mass, model.stiffness)).real
    return math.sqrt(lam.min()) / (2 * math.pi)


def scipy_run(model, phi, f_hz, voltage, periods, steps):
    """solve_ivp on eq. (26) with scalar coefficients; fundamental over the last period."""
    m, d, c = (float(a[0, 0]) for a in (model.mass, model.damping, model.stiffness))
    q, eps = float(model.quadratic.ravel()[0]), float(model.cubic.ravel()[0])
    f = float(model.forcing[0])
    h, g = float(model.parametric_linear[0, 0]), float(model.parametric_quadratic.ravel()[0])
    omega = 2 * math.pi * f_hz

    def rhs(t, y):
        p, v = y
        u = voltage * math.cos(omega * t)
        return (v, ((f + h * p + g * p * p) * u - d * v - c * p - q * p * p - eps * p * p * p) / m)

    period = 1.0 / f_hz
    t_last = (periods - 1) * period + period * np.arange(steps) / steps
    sol = solve_ivp(rhs, (0.0, periods * period), [0.0, 0.0], method="RK45", rtol=1e-9, atol=1e-15,
                    t_eval=t_last)
    w = phi[0] * sol.y[0]
    return 2 * abs(np.fft.rfft(w)[1]) / steps, sol.nfev


def ours(model, x, f_hz, voltage, periods):
    return simulate(model, point=x, frequency_hz=f_hz, voltage=voltage, periods=periods, tol=None)


def main() -> None:
    one, four, x, source = models()
    f1 = first_frequency(one)
    print(f"model: {source}")
    print(f"one mode: f1 = {f1:.6g} Hz, U0 = {VOLTAGE:g} V, output at x = {x:g} m, {PERIODS} periods")

    t0 = time.perf_counter()
    ours(one, x, f1, VOLTAGE, 10)
    compile_time = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = ours(one, x, f1, VOLTAGE, PERIODS)
    t_ours = time.perf_counter() - t0
    phi = r.shape_at_point
    t0 = time.perf_counter()
    a_scipy, nfev = scipy_run(one, phi, f1, VOLTAGE, PERIODS, r.steps_per_period)
    t_scipy = time.perf_counter() - t0
    a_ours = float(r.amplitude_m)
    print(f"  numba first call (compile or cache load): {compile_time:8.3f} s")
    print(f"  {'':24} {'time s':>10} {'amplitude m':>14} {'RHS evaluations':>16}")
    print(f"  {'piezobeam simulate':24} {t_ours:10.4f} {a_ours:14.8e} {4 * PERIODS * r.steps_per_period:16d}")
    print(f"  {'scipy solve_ivp (RK45)':24} {t_scipy:10.4f} {a_scipy:14.8e} {nfev:16d}")
    print(f"  speed-up {t_scipy / t_ours:8.1f} x (target >= 20 x); amplitude difference "
          f"{abs(a_ours / a_scipy - 1) * 100:.2e} % (target < 0.1 %)")

    volts = np.linspace(0.0, 100.0, 100)
    f1_4 = first_frequency(four)
    ours(four, x, f1_4, volts[:2], 10)
    t0 = time.perf_counter()
    batch = simulate(four, point=x, frequency_hz=f1_4, voltage=volts)
    t_batch = time.perf_counter() - t0
    print(f"four modes: 100 voltages 0..100 V at {f1_4:.6g} Hz, one compiled batch, each run until settled")
    print(f"  time {t_batch:.3f} s; {batch.steps_per_period} steps per period; periods per run "
          f"{int(batch.periods_used.min())}..{int(batch.periods_used.max())}; "
          f"{int(batch.settled.sum())} settled, {int((~batch.success).sum())} diverged")
    print(f"  amplitude at 100 V: {float(batch.amplitude_m[-1]):.6e} m "
          f"(linear prediction {float(batch.amplitude_m[1]) / volts[1] * 100:.6e} m)")

    t0 = time.perf_counter()
    warm = simulate(four, point=x, frequency_hz=f1_4, voltage=volts,
                    initial=harmonic_balance_start(four, frequency_hz=f1_4, voltage=volts))
    t_warm = time.perf_counter() - t0
    diff = np.nanmax(np.abs(warm.amplitude_m[1:] / batch.amplitude_m[1:] - 1))
    print(f"  the same, each mode started on its single-harmonic steady state: {t_warm:.3f} s "
          f"({t_batch / t_warm:.2f} x faster), periods per run {int(warm.periods_used.min())}.."
          f"{int(warm.periods_used.max())}; largest amplitude difference {diff:.1e}")


if __name__ == "__main__":
    main()
