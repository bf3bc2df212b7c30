"""The multi-harmonic balance against its Python peers, and on the piezo-beam models.

Run with ``python benchmarks/bench_mhb.py`` (``--no-peers`` skips the peers).  In one run it
prints side by side:

1. NLvib's first example, the Duffing oscillator
   mu q'' + zeta q' + kappa q + gamma q^3 = P cos(Omega t), mu = 1, zeta = 0.05, kappa = 1,
   gamma = 0.1, P = 0.18, with H = 7 harmonics over Omega = 0.5 .. 1.6, computed by
   piezobeam.mhb (in this process) and by the peers from PyPI, ``pyharm-os`` (pyHarm) and
   ``harmonicbalance``, each in its own process from the virtual environment
   benchmarks/.venv-peers (created on first use; not part of the repository).  Every solver
   gets the same band and a residual tolerance of 1e-8; each reports its path, the peak of
   the harmonic-1 amplitude and the time of a warm run (the first run, which includes JIT
   compilation for pyHarm, is printed apart).  Targets: under 0.1 s, 10x the fastest peer.
2. The 4-mode Ritz model of the paper's set-up near mode 1 at 100 V with Hill stability,
   against a slow sweep of the time integrator (piezobeam.integrate.sweep).  Target < 1 s.
3. The paper-mesh finite-element FRF with H = 5.  Target < 10 s.

A part that cannot run (a peer that does not install, an engine function that does not exist
yet) is reported with the reason instead of a number.

Everything runs with one BLAS thread (``OPENBLAS_NUM_THREADS=1`` unless set): on a shared
two-core machine OpenBLAS's threads made a 572 x 572 eigenvalue problem (Hill's matrix of
the FE model at H = 5) 25 times slower (20.7 s against 0.85 s).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import time
import traceback
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy is imported, here and in the peers' processes

HERE = Path(__file__).resolve().parent
PEER_VENV = HERE / ".venv-peers"
PEERS = {"pyharm": "pyharm-os", "harmonicbalance": "harmonicbalance"}

# NLvib's example 01_Duffing
MU, ZETA, KAPPA, GAMMA, P = 1.0, 0.05, 1.0, 0.1, 0.18
H = 7
BAND = (0.5, 1.6)
TOL = 1e-8


# -- peak of a path ------------------------------------------------------------------------------
def peak(omega, amplitude):
    """(Omega, A) at the largest amplitude, refined by a parabola through the three best points."""
    import numpy as np

    omega, amplitude = np.asarray(omega, float), np.asarray(amplitude, float)
    i = int(np.argmax(amplitude))
    if 0 < i < len(amplitude) - 1:
        a0, a1, a2 = amplitude[i - 1 : i + 2]
        denom = a0 - 2 * a1 + a2
        if denom < 0:
            s = 0.5 * (a0 - a2) / denom
            w0, w1, w2 = omega[i - 1 : i + 2]
            return (float(w1 + s * 0.5 * (w2 - w0) + s * s * 0.5 * (w2 - 2 * w1 + w0)),
                    float(a1 - 0.25 * (a0 - a2) * s))
    return float(omega[i]), float(amplitude[i])


# -- the peers, run inside benchmarks/.venv-peers ----------------------------------------------------
def _duffing_pyharm():
    from pyHarm.Maestro import Maestro

    def ground(extra):
        return {"connect": {"sub": [0]}, "dirs": [0]} | extra

    idata = {
        "export": {"status": False},
        "analysis": {"FRF": {"study": "frf", "puls_inf": BAND[0], "puls_sup": BAND[1], "ds0": 0.05,
                             "ds_min": 1e-6, "ds_max": 0.1, "sign_ds": 1, "verbose": False,
                             "solver": "NewtonRaphson", "predictor": "tangent", "corrector": "arc_length",
                             "solver_options": {"tol_residual": TOL, "tol_delta_x": TOL}}},
        "system": {"type": "Base", "nh": H, "nti": 64},
        "substructures": {"sub": {"type": "onlydofs", "ndofs": 1, "matrix": {}, "nnodes": 1}},
        "connectors": {
            "mass": ground({"type": "GOElement", "dto": 2, "xo": 1, "k": MU}),
            "damping": ground({"type": "LinearDamper", "k": ZETA}),
            "spring": ground({"type": "LinearSpring", "k": KAPPA}),
            "cubic": ground({"type": "CubicSpring", "k": GAMMA}),
            "force": ground({"type": "CosinusForcing", "amp": P}),
        },
    }
    import logging

    logging.disable(logging.CRITICAL)
    maestro = Maestro(idata)
    maestro.operate()
    sols = [s for s in maestro.nls["FRF"].SolList if s.flag_accepted]
    x = [s.x for s in sols]
    # dof order: harmonic 0 (cos), then cos and sin of harmonics 1..H; Omega last
    return [v[-1] for v in x], [(v[1] ** 2 + v[2] ** 2) ** 0.5 for v in x]


def _duffing_harmonicbalance():
    from harmonicbalance.fourier import Fourier
    from harmonicbalance.predictorcorrector import PredictorCorrectorSolver

    def residual(X):
        U = Fourier(omega=X.omega, n=H)
        U[1] = 1.0
        return MU * X.dt().dt() + ZETA * X.dt() + KAPPA * X + GAMMA * X**3 - P * U

    X0 = Fourier(omega=BAND[0], n=H)
    X0[1] = P / (KAPPA - MU * BAND[0] ** 2)
    solver = PredictorCorrectorSolver(residual, X0, BAND[0], BAND[1], 0.02, use_jac=True, method="hybr", tol=TOL)
    with contextlib.redirect_stdout(io.StringIO()):  # the package prints the time of every call
        solver.solve()
    sols = solver.solutions
    return [s.omega for s in sols], [float((s.coeffs_cos[0] ** 2 + s.coeffs_sin[0] ** 2) ** 0.5) for s in sols]


def run_peer(name: str) -> dict:
    """Solve the Duffing FRF with one peer twice (cold, then warm); a JSON-able summary."""
    from importlib.metadata import version

    solve = {"pyharm": _duffing_pyharm, "harmonicbalance": _duffing_harmonicbalance}[name]
    out = {"name": name, "package": PEERS[name], "version": version(PEERS[name])}
    t0 = time.perf_counter()
    solve()
    out["seconds_first"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    omega, amplitude = solve()
    out["seconds"] = time.perf_counter() - t0
    out["points"] = len(omega)
    out["omega_range"] = [min(omega), max(omega)]
    out["peak_omega"], out["peak_amplitude"] = peak(omega, amplitude)
    return out


def _ensure_peer_venv() -> tuple[Path | None, dict]:
    """The peers' interpreter, and {package: reason} for each peer that did not install."""
    python = PEER_VENV / "bin" / "python"
    failures = {}
    if not python.exists():
        print(f"creating {PEER_VENV.relative_to(HERE.parent)} for the peers (once) ...", flush=True)
        try:
            subprocess.run([sys.executable, "-m", "venv", str(PEER_VENV)], check=True, capture_output=True)
            (PEER_VENV / ".gitignore").write_text("*\n")
        except subprocess.CalledProcessError as err:
            return None, {p: f"cannot create a virtual environment: {err.stderr.decode()[-300:]}"
                          for p in PEERS.values()}
    for package in PEERS.values():
        check = subprocess.run([str(python), "-m", "pip", "show", "-q", package], capture_output=True)
        if check.returncode == 0:
            continue
        print(f"installing {package} into the peers' environment ...", flush=True)
        inst = subprocess.run([str(python), "-m", "pip", "install", "-q", package], capture_output=True, text=True)
        if inst.returncode != 0:
            lines = [l for l in (inst.stderr or inst.stdout).splitlines() if l.strip() and "WARNING" not in l]
            failures[package] = "pip install failed: " + (lines[-1] if lines else f"exit {inst.returncode}")
    return python, failures


def peers_duffing() -> list[dict]:
    python, failures = _ensure_peer_venv()
    rows = []
    for name, package in PEERS.items():
        if python is None or package in failures:
            rows.append({"name": name, "package": package, "error": failures.get(package, "no environment")})
            continue
        proc = subprocess.run([str(python), __file__, "--peer", name], capture_output=True, text=True,
                              timeout=1800, cwd=PEER_VENV,  # pyHarm writes its state into the working directory
                              env=os.environ | {"PYTHONWARNINGS": "ignore"})
        last = proc.stdout.strip().splitlines()[-1:] if proc.stdout.strip() else []
        try:
            rows.append(json.loads(last[0]))
        except (IndexError, json.JSONDecodeError):
            tail = [l for l in proc.stderr.splitlines() if l.strip()][-1:]
            rows.append({"name": name, "package": package,
                         "error": f"did not run: {tail[0] if tail else f'exit {proc.returncode}'}"})
    return rows


# -- piezobeam.mhb ---------------------------------------------------------------------------
def _unavailable(part: str, err: BaseException) -> dict:
    return {"error": f"{part} could not run: {type(err).__name__}: {err}"}


def _best_of(func, repeats=3):
    """(result, seconds): the fastest of ``repeats`` warm runs after one untimed run."""
    result = func()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - t0)
    return result, min(times)


def piezobeam_duffing() -> list[dict]:
    """NLvib's Duffing FRF by piezobeam.mhb, without and with Hill stability."""
    try:
        import numpy as np

        from piezobeam.mhb import PolynomialModel, frequency_response
    except ImportError as err:
        return [{"name": "piezobeam.mhb", "package": "piezobeam"} | _unavailable("piezobeam.mhb", err)]
    from importlib.metadata import version

    duffing = PolynomialModel([[MU]], [[ZETA]], [[KAPPA]], [(0, GAMMA, [3])], [(0, P, [0])])
    band_hz = (BAND[0] / (2 * np.pi), BAND[1] / (2 * np.pi))
    rows = []
    for name, stability in (("piezobeam.mhb", False), ("  + Hill", True)):
        t0 = time.perf_counter()
        frequency_response(duffing, voltage=1.0, band_hz=band_hz, harmonics=H, stability=stability,
                           bifurcations=stability, tolerance=TOL)
        first = time.perf_counter() - t0
        path, seconds = _best_of(lambda stability=stability: frequency_response(
            duffing, voltage=1.0, band_hz=band_hz, harmonics=H, stability=stability, bifurcations=stability,
            tolerance=TOL))
        omega = 2 * np.pi * path.frequency_hz
        row = {"name": name, "package": "piezobeam", "version": version("piezobeam"), "seconds": seconds,
               "seconds_first": first, "points": path.size, "omega_range": [omega.min(), omega.max()]}
        row["peak_omega"], row["peak_amplitude"] = peak(omega, path.amplitude_m)
        if not path.success:
            row["note"] = path.message
        if stability:
            row["note"] = "folds at Omega = " + ", ".join(
                f"{2 * np.pi * b.frequency_hz:.5f}" for b in path.bifurcations if b.kind == "fold")
            row["note"] += f"; unstable points {int((~path.stable).sum())} of {path.size}"
        rows.append(row)
    return rows


def converged_peak() -> str:
    """The Duffing peak from a path with steps 50x shorter: what every solver's peak estimates."""
    try:
        import numpy as np

        from piezobeam.mhb import PolynomialModel, frequency_response
        from piezobeam.mhb.continuation import Settings
    except ImportError as err:
        return _unavailable("the converged peak", err)["error"]
    duffing = PolynomialModel([[MU]], [[ZETA]], [[KAPPA]], [(0, GAMMA, [3])], [(0, P, [0])])
    path = frequency_response(duffing, voltage=1.0, band_hz=(BAND[0] / (2 * np.pi), BAND[1] / (2 * np.pi)),
                              harmonics=H, stability=False, bifurcations=False, tolerance=TOL,
                              settings=Settings(step=0.005, step_max=0.005))
    w, a = peak(2 * np.pi * path.frequency_hz, path.amplitude_m)
    return f"  converged peak (piezobeam.mhb, {path.size} points, steps <= 0.005): Omega = {w:.6f}, |Q1| = {a:.6f}"


def beam_four_modes() -> list[str]:
    """The 4-mode Ritz model near mode 1 at 100 V: balance with Hill stability vs. a sweep."""
    head = "4-mode Ritz model of the paper's set-up, 100 V, 15.0 .. 16.0 Hz, x = 0.37 m"
    try:
        import numpy as np

        from piezobeam.integrate import sweep
        from piezobeam.mhb import frequency_response
        from piezobeam.mhb.models import ritz_model
        from piezobeam.rom import reduced_model
        from piezobeam.system import default_system
    except ImportError as err:
        return [head, "  " + _unavailable("the 4-mode FRF", err)["error"]]
    rom = reduced_model(default_system(), modes=range(4))
    model = ritz_model(rom, point=0.37)
    lines = [head]
    for harmonics in (1, 3, 5):
        path, seconds = _best_of(lambda harmonics=harmonics: frequency_response(
            model, voltage=100.0, band_hz=(15.0, 16.0), harmonics=harmonics), repeats=2)
        stable = path.stable
        top = int(np.argmax(np.where(stable, path.amplitude_m, -np.inf)))
        folds = ", ".join(f"{b.frequency_hz:.4f} Hz ({b.amplitude_m * 1e3:.3f} mm)"
                          for b in path.bifurcations if b.kind == "fold")
        verdict = "" if harmonics != 5 else f"  [target < 1 s: {'ok' if seconds < 1 else 'MISSED'}]"
        lines.append(f"  balance H = {harmonics}: {seconds:6.3f} s, {path.size} points, "
                     f"{int((~stable).sum())} unstable; highest stable {path.amplitude_m[top] * 1e3:.3f} mm "
                     f"at {path.frequency_hz[top]:.4f} Hz; folds {folds or 'none'}{verdict}")
        if not path.success:
            lines.append(f"    ({path.message})")
    t0 = time.perf_counter()
    sw = sweep(rom, band_hz=(15.0, 16.0), voltage=100.0, point=0.37)
    seconds = time.perf_counter() - t0
    for label, curve in (("up", sw.up), ("down", sw.down)):
        j = curve.jump()
        f_jump, before, after = (j.frequency_hz, j.from_m, j.to_m) if j else (np.nan,) * 3
        lines.append(f"  sweep {label:4s} ({sw.periods} cycles, {sw.rate_hz_per_s:.3g} Hz/s): highest "
                     f"{curve.amplitude_m.max() * 1e3:.3f} mm "
                     f"at {curve.frequency_hz[np.argmax(curve.amplitude_m)]:.4f} Hz; "
                     f"jump at {f_jump:.4f} Hz, {before * 1e3:.3f} -> {after * 1e3:.3f} mm")
    lines.append(f"  sweeps up and down: {seconds:.1f} s")
    return lines


def beam_fem() -> list[str]:
    """The paper-mesh FE model (13 elements) near mode 1 with H = 5 and Hill stability."""
    head = "FE model, paper mesh, H = 5, 15.0 .. 16.0 Hz, with Hill stability"
    try:
        import numpy as np

        from piezobeam.fem import FEModel
        from piezobeam.mhb import frequency_response
        from piezobeam.mhb.models import fem_model
        from piezobeam.system import default_system
    except ImportError as err:
        return [head, "  " + _unavailable("the FE FRF", err)["error"]]
    fe = FEModel.from_system(default_system())
    model = fem_model(fe, point=0.37)
    lines = [head + f" ({model.n} DOFs, {len(model.pattern[0])} Jacobian non-zeros)"]
    for voltage, max_steps in ((10.0, None), (100.0, 150)):
        t0 = time.perf_counter()
        try:
            path = frequency_response(model, voltage=voltage, band_hz=(15.0, 16.0), harmonics=5,
                                      tolerance=TOL, max_steps=max_steps)
        except Exception as err:  # the benchmark reports, it does not stop
            lines.append(f"  {voltage:5.0f} V: failed: {type(err).__name__}: {err}")
            continue
        seconds = time.perf_counter() - t0
        i = int(np.argmax(path.amplitude_m))
        verdict = f"[target < 10 s: {'ok' if seconds < 10 and path.success else 'MISSED'}]"
        lines.append(f"  {voltage:5.0f} V: {seconds:6.2f} s, {path.size} points, {path.rejected} rejected steps, "
                     f"{int((~path.stable).sum())} unstable; largest {path.amplitude_m[i] * 1e3:.3f} mm at "
                     f"{path.frequency_hz[i]:.4f} Hz (peak strain {np.nanmax(path.peak_strain):.3g}) {verdict}")
        lines.append(f"         {path.message}")
    return lines


# -- printing -------------------------------------------------------------------------------------
def print_duffing(rows: list[dict]) -> None:
    print(f"Duffing FRF (NLvib example 1): H = {H}, Omega {BAND[0]} .. {BAND[1]}, tolerance {TOL:g}")
    ok = [r for r in rows if "error" not in r]
    ours = next((r for r in ok if r["name"] == "piezobeam.mhb"), None)
    fastest_peer = min((r["seconds"] for r in ok if r["package"] != "piezobeam"), default=None)
    print(f"  {'solver':16s} {'version':>9s} {'points':>7s} {'peak Omega':>11s} {'peak |Q1|':>10s} "
          f"{'warm (s)':>9s} {'first (s)':>9s} {'x piezobeam':>11s}")
    for r in rows:
        if "error" in r:
            print(f"  {r['name']:16s} {r['error']}")
            continue
        ratio = f"{r['seconds'] / ours['seconds']:11.1f}" if ours else f"{'-':>11s}"
        print(f"  {r['name']:16s} {r['version']:>9s} {r['points']:7d} {r['peak_omega']:11.5f} "
              f"{r['peak_amplitude']:10.5f} {r['seconds']:9.3f} {r['seconds_first']:9.3f} {ratio}")
        if r.get("note"):
            print(f"  {'':16s} {r['note']}")
    if ours and fastest_peer:
        speed = fastest_peer / ours["seconds"]
        print(f"  piezobeam.mhb: {ours['seconds'] * 1e3:.1f} ms (target < 100 ms: "
              f"{'ok' if ours['seconds'] < 0.1 else 'MISSED'}); {speed:.1f}x the fastest peer "
              f"(target >= 10x: {'ok' if speed >= 10 else 'MISSED'})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer", choices=list(PEERS), help=argparse.SUPPRESS)
    parser.add_argument("--no-peers", action="store_true", help="skip the peers (no virtual environment)")
    args = parser.parse_args(argv)
    if args.peer:  # inside the peers' environment: one JSON line on stdout
        try:
            print(json.dumps(run_peer(args.peer)))
        except Exception as err:  # report, never hide, why a peer failed
            traceback.print_exc()
            print(json.dumps({"name": args.peer, "package": PEERS[args.peer],
                              "error": f"failed: {type(err).__name__}: {err}"}))
        return 0
    rows = piezobeam_duffing()
    if not args.no_peers:
        rows += peers_duffing()
    print(f"BLAS threads: {os.environ['OPENBLAS_NUM_THREADS']}")
    print_duffing(rows)
    print(converged_peak())
    print()
    for line in beam_four_modes():
        print(line)
    print()
    for line in beam_fem():
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
