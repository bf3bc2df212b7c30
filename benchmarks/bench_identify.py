"""Time to identify two non-linear parameters plus alpha and beta from a 30-point curve.

Run: ``/work/venv/bin/python benchmarks/bench_identify.py [--repeat N]``.  Prints the wall
time of the fit (modes computed once beforehand and passed in, as the CLI and a user reuse
them), the time of that modal analysis, the number of model evaluations (harmonic-balance solves,
residuals and Jacobians), the cost of one evaluation, and what was identified.  Target: the
fit below 1 s.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from piezobeam.identify import fit, synthesize
from piezobeam.identify.coefficients import nonlinear_scalars
from piezobeam.identify.parameters import ParameterSpace
from piezobeam.identify.problem import Problem
from piezobeam.modal import exact_modes
from piezobeam.system import default_system

PARAMETERS = ("youngs_modulus_2", "d31_2", "alpha", "beta")
FAR = {"youngs_modulus_2": -1.4e19, "d31_2": -0.0036, "alpha": 0.05, "beta": 1e-5}


def main(repeat: int = 3) -> None:
    system = default_system()
    t0 = time.perf_counter()
    modal = exact_modes(system, 3)
    t_modes = time.perf_counter() - t0
    f1 = modal.frequencies_hz[0]
    f = 15.58  # the paper's Fig. 3 frequency, 0.016 % above the model's f1 (at f1 exactly the
    # sign of E_c^(2) is not seen: eps1 enters the balance squared there)
    curve = synthesize(system, np.linspace(3, 100, 30), frequency_hz=f, point=0.37, noise=0.01, seed=7, modal=modal)

    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fit(system, curve, PARAMETERS, start=FAR, modal=modal)
        times.append(time.perf_counter() - t0)

    problem = Problem.build(system, curve, modal=modal)
    space = ParameterSpace.build(system, problem.material, PARAMETERS, problem.strain_reference,
                                 modal.omega[0])
    fun = problem.residual_function(space)
    t0 = time.perf_counter()
    for _ in range(200):
        fun(space.x0)
    t_eval = (time.perf_counter() - t0) / 200
    t0 = time.perf_counter()
    for _ in range(50):
        problem.jacobian(space, space.x0)
    t_jac = (time.perf_counter() - t0) / 50
    t0 = time.perf_counter()
    for _ in range(200):
        problem.coefficients(nonlinear_scalars(system.material("PIC151")), 0.15, 3e-6)
    t_coef = (time.perf_counter() - t0) / 200

    print(f"curve: {len(curve)} points, amplitude vs voltage at {f:.4f} Hz (model f1 = {f1:.4f} Hz), "
          "1 % noise")
    print(f"fit of {', '.join(PARAMETERS)} from starts 10x off, {8} starting points")
    print(f"  wall time (modes given):   best {min(times):.3f} s, median {np.median(times):.3f} s")
    print(f"  modal analysis (once):     {t_modes:.3f} s")
    print(f"  model evaluations:         {result.nfev}")
    print(f"  one residual evaluation:   {1e3 * t_eval:.3f} ms; one Jacobian {1e3 * t_jac:.3f} ms; "
          f"single-mode coefficients {1e6 * t_coef:.1f} us")
    print(f"  identified individually:   {', '.join(result.identifiable)}")
    print(f"  not identifiable:          {', '.join(result.not_identifiable) or '-'}")
    for name, e in result.parameters.items():
        err = "n/a" if e.stderr is None else f"{e.stderr:.3g}"
        print(f"    {name:18s} {e.value: .5g} +- {err} {e.unit}")
    print(f"  equal-cost alternatives:   {len(result.alternatives)}; rms residual "
          f"{np.sqrt(np.mean(result.residuals**2)):.4f}")
    print(f"  target < 1 s: {'met' if min(times) < 1.0 else 'NOT met'}")


def design_section(repeat: int) -> None:
    """Design ranking: the default candidates (15) of the paper's set-up for E_c^(1), d31^(1).

    At weak-field nominal values (10 % change of E_c and d31 at a strain of 1e-4): with Table
    2's d31^(1) every asymmetric candidate is unstable and fails at once.
    """
    from piezobeam.identify.design import design_experiment

    system = default_system()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        ranking = design_experiment(system, ["youngs_modulus_1", "d31_1"],
                                    nominal={"youngs_modulus_1": 6.67e13, "d31_1": 2.1e-7})
        times.append(time.perf_counter() - t0)
    n = len(ranking.scores)
    print(f"design ranking: {n} default candidates, E_c^(1) and d31^(1), H = {ranking.harmonics}")
    print(f"  wall time: best {min(times):.3f} s, median {np.median(times):.3f} s "
          f"({1e3 * min(times) / n:.0f} ms per candidate); balance solves {ranking.nfev}")
    print(f"  best for d31_1: {ranking.best['d31_1']}")


# ---------------------------------------------------------------- time records to harmonics


def records_to_harmonics(repeat: int = 3, count: int = 20, duration: float = 2.0, rate: float = 10e3) -> None:
    """20 records of 2 s at 10 kHz (displacement and drive, CSV) to harmonics 0..3.

    Each record: a fundamental near 15.6 Hz that starts from rest (transient time constant
    0.15 s), 3 Omega and a mean, 1 % noise; read from files, then extracted.  Target: the
    extraction under 1 s.
    """
    import tempfile
    from pathlib import Path

    from piezobeam.records import Record, extract_harmonics, read_records, write_record

    rng = np.random.default_rng(0)
    t = np.arange(int(duration * rate)) / rate
    folder = Path(tempfile.mkdtemp())
    for i in range(count):
        f = 15.0 + 0.05 * i
        w = 2 * np.pi * f
        x = 1e-3 * (np.cos(w * t - 1.2) - np.exp(-t / 0.15) * np.cos(0.97 * w * t)) + 2e-5 * np.cos(3 * w * t)
        x += 5e-6 + 1e-5 * rng.standard_normal(t.size)
        write_record(folder / f"r{i:02d}.csv", Record(response=x, quantity="displacement", sample_rate_hz=rate,
                                                       start_s=0.0, frequency_hz=f, voltage=10.0 + i,
                                                       point=0.37, drive=(10.0 + i) * np.cos(w * t)))
    read_times, extract_times, extract_cpu = [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        records = read_records(folder)
        read_times.append(time.perf_counter() - t0)
        t0, c0 = time.perf_counter(), time.process_time()
        table = extract_harmonics(records, harmonics=3)
        extract_times.append(time.perf_counter() - t0)
        extract_cpu.append(time.process_time() - c0)
    best = min(extract_times)
    print(f"\n{count} time records of {duration:g} s at {rate / 1e3:g} kHz ({t.size} samples each, CSV) "
          "to harmonics 0..3")
    print(f"  read (CSV, {count} files):   best {min(read_times):.3f} s")
    print(f"  extraction:                best {best:.3f} s, median {np.median(extract_times):.3f} s "
          f"({1e3 * best / count:.1f} ms per record); CPU time {min(extract_cpu):.3f} s")
    print(f"  {table.message}; periods discarded {table.periods_discarded.min()}-{table.periods_discarded.max()}")
    print(f"  target < 1 s: {'met' if best < 1.0 else 'NOT met'} (ratio {best / 1.0:.2f})")


# ---------------------------------------------------------------- joint fit of three experiments


def joint_section(repeat: int = 2) -> None:
    """Three experiments of one material (symmetric, bottom patch shifted 35 mm, one-sided),
    each 2 frequencies x 4 voltages recorded in time (1-mode Ritz model integrated from rest,
    12 s at 2 kHz, 1 um noise), extracted to harmonics 0..3, fitted jointly by the multi-harmonic
    balance (H = 3): E_c^(1), d31^(1), E_c^(2), d31^(2) shared, alpha per experiment, from starts
    2x off.  Target: under 10 s on one core (the compiled integrator's threads are not in it)."""
    from dataclasses import replace

    from piezobeam.identify import Candidate
    from piezobeam.identify.candidates import layout
    from piezobeam.identify.joint import Experiment, fit_experiments
    from piezobeam.identify.observations import parse_harmonics
    from piezobeam.identify.profile import with_value
    from piezobeam.records import extract_harmonics
    from piezobeam.records.synthetic import simulated_records
    from piezobeam.rom import reduced_model
    from piezobeam.system import Damping

    true = {"youngs_modulus_1": 6.67e13, "d31_1": 2.1e-7, "youngs_modulus_2": -1.4e18, "d31_2": -0.036}
    base = replace(default_system(), damping=Damping(2.0, 3.165e-6))
    mat = base.patches[0].material
    for n, v in true.items():
        base = with_value(base, mat, n, v)
    start = base
    for n, v in true.items():
        start = with_value(start, mat, n, 2 * v)
    experiments = []
    for cand in (Candidate("symmetric"), Candidate("shift 35 mm", shift=0.035),
                 Candidate("one-sided", one_sided=True)):
        system = layout(base, cand)
        modal = exact_modes(system, 1)
        f1 = modal.frequencies_hz[0]
        F, U = np.meshgrid([0.99 * f1, 1.01 * f1], [25.0, 50.0, 75.0, 100.0], indexing="ij")
        recs = simulated_records(reduced_model(system, modes=(0,), modal=modal), 0.37, F.ravel(), U.ravel(),
                                 duration_s=12.0, sample_rate_hz=2000, noise_m=1e-6, seed=len(experiments))
        data = parse_harmonics(extract_harmonics(recs, harmonics=3).to_csv(), cand.name)
        experiments.append(Experiment(cand.name, layout(start, cand), data, modes=(1,), harmonics=3))
    times, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        result = fit_experiments(experiments, shared=list(true), separate=["alpha"])
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    best = min(times)
    print(f"\njoint fit of 3 experiments ({sum(len(e.data) for e in experiments)} records, "
          f"{result.residuals.size} observations), 1-mode multi-harmonic balance H = 3, "
          f"{len(result.labels)} parameters")
    print(f"  wall time: best {best:.3f} s, median {np.median(times):.3f} s; CPU time {min(cpu):.3f} s; "
          f"{result.nfev} residual evaluations, {result.newton} Newton runs")
    print(f"  chi2 = {result.chi2:.1f} on {result.dof} ({'consistent' if result.consistent else 'inconsistent'})")
    for n, v in true.items():
        e = result.parameters[n]
        print(f"    {n:18s} {e.value: .5g} +- {e.stderr if e.stderr is None else f'{e.stderr:.3g}'} "
              f"(true {v:g}) {e.status}")
    print(f"  target < 10 s: {'met' if best < 10.0 else 'NOT met'} (ratio {best / 10.0:.2f})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    main(args.repeat)
    records_to_harmonics(args.repeat)
    design_section(args.repeat)
    joint_section(min(args.repeat, 2))
