"""``piezobeam simulate``: time integration of the n-mode model (steady state or sweeps)."""

from __future__ import annotations

import math
from collections.abc import Callable

import click
import numpy as np

from ..errors import PiezobeamError, SolverError
from .common import (
    check_outputs,
    emit_json,
    finite_float,
    json_option,
    plot_option,
    progress,
    quantity,
    resolve_system,
    save_figure,
    system_argument,
    whole_number,
)

__all__ = ["command"]

_HARMONICS_SHOWN = 5
_TABLE_ROWS = 12
MIN_SWEEP_CYCLES = 2 * _TABLE_ROWS  # fewer excitation cycles per sweep cannot resolve a curve
MAX_SWEEP_STEPS = 1e10              # RK4 steps of both sweeps: ~15 min for one mode at ~1e7 steps/s


@click.command("simulate")
@system_argument
@click.option("--frequency", type=quantity("frequency", minimum=0, strictly=True), default=None,
              help="Excitation frequency, Hz; default: the first natural frequency of the chosen "
                   "Ritz model (its --basis and --modes).")
@click.option("--voltage", type=quantity("voltage", minimum=0), required=True, help="Voltage amplitude U0, V.")
@click.option("--point", type=quantity("length"), default=None,
              help="Output point x, m or with a unit ('370 mm'); default: the system's.")
@click.option("--modes", type=click.IntRange(1, 12), default=1, show_default=True,
              help="Number N of shape functions (modes 1..N, fully coupled, eq. 25).")
@click.option("--basis", type=click.Choice(["piezo", "bare"]), default="piezo", show_default=True,
              help="Shape functions: eigenfunctions of the patched beam or of the bare beam.")
@click.option("--periods", type=whole_number(minimum=6), default=None,
              help="Most excitation periods to reach the steady state (default: from the damping); "
                   "with --sweep, the length of each sweep in periods.")
@click.option("--sweep", "sweep_range", nargs=2, type=quantity("frequency", minimum=0, strictly=True),
              default=None, metavar="FMIN FMAX",
              help="Sweep slowly up from FMIN to FMAX and down again, each from a steady state.")
@click.option("--rate", type=finite_float(minimum=0, strictly=True), default=None,
              help="Sweep rate |df/dt|, Hz/s (instead of --periods); default: quasi-static.")
@click.option("--tol", type=finite_float(minimum=0, strictly=True, maximum=0.5), default=1e-6,
              show_default=True, help="Relative change of the fundamental over 5 periods that counts as settled.")
@click.option("--convention", type=click.Choice(["consistent", "paper"]), default=None,
              help="Read the non-linear parameters under this convention (default: the file's).")
@click.option("--start", type=click.Choice(["rest", "harmonic-balance"]), default="rest", show_default=True,
              help="Initial state: at rest, or each mode on its lowest stable single-harmonic steady "
                   "state (settles in fewer periods).")
@json_option
@plot_option
def command(file, frequency, voltage, point, modes, basis, periods, sweep_range, rate, tol, convention,
            start, as_json, plot_path, force) -> None:
    """Integrate the N-mode model under U0 cos(Omega t) until it is periodic, or sweep.

    Prints the fundamental-harmonic amplitude at the point, the peak |w| over a period and
    the leading harmonics (multiples of Omega).  With --sweep, prints both sweep curves
    (amplitude per excitation cycle against the instantaneous frequency) and their jumps.
    With geometry = "inextensible" the steady state is the periodic orbit found by shooting
    from the balance at the voltage (--periods, --tol, --start do not apply; no --sweep).
    """
    from ..rom import reduced_model

    check_outputs([plot_path], [file], force)
    system = resolve_system(file, convention)
    x = _point(system, point)
    model = reduced_model(system, modes=range(modes), basis=basis)
    f1 = _first_frequency(model)
    context = {"point_m": x, "modes": modes, "basis": basis, "convention": system.convention,
               "voltage_v": voltage, "natural_frequency_hz": f1}
    if sweep_range is not None:
        _sweep(model, x, voltage, sweep_range, periods, rate, tol, context, as_json, plot_path)
    else:
        if rate is not None:
            raise PiezobeamError("--rate applies to --sweep only")
        hz = f1 if frequency is None else frequency
        _steady(model, x, hz, voltage, periods, tol, start, context, as_json, plot_path)


def _point(system, point) -> float:
    return system.check_point(system.default_point if point is None else point, "--point")


def _first_frequency(model) -> float:
    import scipy.linalg

    lam = scipy.linalg.eigh(model.stiffness, model.mass, eigvals_only=True)
    return math.sqrt(max(lam[0], 0.0)) / (2 * math.pi)


def _reporter(advance: Callable[[int], None]) -> Callable[[int, int], None]:
    shown = [0]

    def report(done: int, total: int) -> None:
        pct = int(100 * done / max(total, 1))
        advance(pct - shown[0])
        shown[0] = pct

    return report


def _header(context) -> str:
    return (f"x = {context['point_m']:g} m, {context['modes']} mode(s), {context['basis']} basis, "
            f"convention {context['convention']}, U0 = {context['voltage_v']:g} V "
            f"(first natural frequency {context['natural_frequency_hz']:.6g} Hz)")


def _has_inertia(model) -> bool:
    """The reduced model carries the inextensible beam's longitudinal inertia (rate terms)."""
    return getattr(model, "inertia", None) is not None


def _steady(model, x, hz, voltage, periods, tol, start, context, as_json, plot_path) -> None:
    from ..integrate import harmonic_balance_start, simulate

    if _has_inertia(model):
        _steady_orbit(model, x, hz, voltage, context, as_json, plot_path)
        return
    initial = harmonic_balance_start(model, frequency_hz=hz, voltage=voltage) if start == "harmonic-balance" else None
    with progress(100, "time integration", enabled=not as_json) as advance:
        result = simulate(model, point=x, frequency_hz=hz, voltage=voltage, periods=periods, tol=tol, initial=initial,
                          progress=_reporter(advance))
    if not result.success:
        raise SolverError(f"the response diverged at {hz:g} Hz, {voltage:g} V: {result.message[()]}")
    if plot_path is not None:
        save_figure(result.plot_overview(), plot_path)
    h = result.harmonics
    record = result.to_dict(harmonics=_HARMONICS_SHOWN) | {"frequency_hz": hz} | context
    if as_json:
        emit_json(record)
        return
    click.echo(_header(context))
    click.echo(f"excitation {hz:.6g} Hz: {result.message[()]}")
    click.echo(f"amplitude (fundamental) {float(result.amplitude_m):.6e} m, peak |w| {float(result.peak_m):.6e} m")
    if math.isfinite(result.peak_strain):
        click.echo(f"peak strain in the ceramic {float(result.peak_strain):.3e}")
    click.echo("harmonics at the point (multiple of Omega: amplitude m, relative to the fundamental)")
    a1 = float(result.amplitude_m)
    for k in range(_HARMONICS_SHOWN + 1):
        rel = f"{h[k] / a1:.3e}" if a1 > 0 else "n/a (no response)"
        click.echo(f"  {k:>2}: {h[k]:.4e}  {rel}")


def _steady_orbit(model, x, hz, voltage, context, as_json, plot_path) -> None:
    """Models with acceleration-dependent terms: the periodic orbit by balance-seeded shooting on
    the generic integrator (piezobeam.geometry.periodic_response); the same record keys."""
    from ..geometry.orbit import periodic_response
    from ..mhb.models import ritz_model

    if voltage <= 0:
        raise PiezobeamError("--voltage: must be positive for geometry = \"inextensible\" (the periodic orbit "
                             "is found from the balance at that voltage)")
    with progress(1, "periodic orbit", enabled=not as_json) as advance:
        result = periodic_response(ritz_model(model, point=x), frequency_hz=hz, voltage=voltage,
                                   harmonics=max(_HARMONICS_SHOWN, 7))
        advance(1)
    if not result.success:
        raise SolverError(f"the periodic orbit at {hz:g} Hz, {voltage:g} V failed: {result.message}")
    if plot_path is not None:
        save_figure(result.plot(), plot_path)
    h = result.harmonics_m
    record = {
        "frequency_hz": hz, "amplitude_m": result.amplitude_m, "peak_m": result.peak_m,
        "mean_m": float(h[0]), "harmonics": {str(k): float(h[k]) for k in range(1, _HARMONICS_SHOWN + 1)},
        "settled": True, "periods": 1, "relative_change": abs(result.amplitude_m / result.balance_amplitude_m - 1),
        "peak_strain": result.peak_strain, "steps_per_period": None, "message": result.message,
        "stable": result.stable, "balance_amplitude_m": result.balance_amplitude_m, **context}
    if as_json:
        emit_json(record)
        return
    click.echo(_header(context))
    click.echo(f"excitation {hz:.6g} Hz: {result.message}")
    click.echo(f"amplitude (fundamental) {result.amplitude_m:.6e} m (balance {result.balance_amplitude_m:.6e} m), "
               f"peak |w| {result.peak_m:.6e} m")
    if math.isfinite(result.peak_strain):
        click.echo(f"peak strain in the ceramic {result.peak_strain:.3e}")
    click.echo("harmonics at the point (multiple of Omega: amplitude m, relative to the fundamental)")
    for k in range(_HARMONICS_SHOWN + 1):
        rel = f"{h[k] / result.amplitude_m:.3e}" if result.amplitude_m > 0 else "n/a (no response)"
        click.echo(f"  {k:>2}: {h[k]:.4e}  {rel}")


def _sweep(model, x, voltage, sweep_range, periods, rate, tol, context, as_json, plot_path) -> None:
    from ..integrate import sweep
    from ..integrate.sweep import chirp_cycles

    if _has_inertia(model):
        raise PiezobeamError("--sweep: not available for geometry = \"inextensible\" (the fixed-step integrator "
                             "has no longitudinal inertia); use piezobeam frf, or simulate without --sweep")
    fmin, fmax = sweep_range
    if not fmin < fmax:
        raise PiezobeamError(f"--sweep: FMIN must be below FMAX, got {fmin:g} Hz and {fmax:g} Hz")
    if rate is not None and chirp_cycles(fmin, fmax, rate) < MIN_SWEEP_CYCLES:
        fastest = chirp_cycles(fmin, fmax, MIN_SWEEP_CYCLES)
        raise PiezobeamError(f"--rate: {rate:g} Hz/s sweeps {fmin:g} to {fmax:g} Hz in fewer than "
                             f"{MIN_SWEEP_CYCLES} excitation cycles; use at most {fastest:.4g} Hz/s")
    _check_sweep_work(model, voltage, fmin, fmax, periods, rate)
    with progress(100, "frequency sweep", enabled=not as_json) as advance:
        result = sweep(model, band_hz=(fmin, fmax), voltage=voltage, point=x, periods=periods, rate=rate, tol=tol,
                       progress=_reporter(advance))
    for curve in (result.up, result.down):
        if not curve.success:
            raise SolverError(f"{curve.message} ({voltage:g} V, {fmin:g} to {fmax:g} Hz)")
    if plot_path is not None:
        save_figure(result.plot(), plot_path)
    if as_json:
        emit_json(result.to_dict() | context)
        return
    click.echo(_header(context))
    click.echo(f"sweeps of {result.periods} periods each at {result.rate_hz_per_s:.3g} Hz/s")
    for name, curve in (("up", result.up), ("down", result.down)):
        _print_curve(name, curve)


def _check_sweep_work(model, voltage, fmin, fmax, periods, rate) -> None:
    """Refuse a sweep whose RK4 steps (cycles x steps per cycle, both ways) exceed MAX_SWEEP_STEPS."""
    from ..integrate import default_rate
    from ..integrate._coefficients import pack
    from ..integrate._setup import steps_per_period
    from ..integrate.sweep import chirp_cycles

    coef = pack(model)
    if periods is None:
        periods = chirp_cycles(fmin, fmax, rate or default_rate(coef, band_hz=(fmin, fmax)))
    steps = steps_per_period(coef, 2 * math.pi * np.linspace(fmin, fmax, 64), voltage)
    work = 2.0 * periods * steps
    if work > MAX_SWEEP_STEPS:
        raise PiezobeamError(f"--sweep: {fmin:g} to {fmax:g} Hz needs about {periods:.3g} cycles of {steps} "
                             f"time steps each way, {work:.2g} steps in all (at most {MAX_SWEEP_STEPS:.0e}); "
                             "narrow the band, raise --rate or give fewer --periods")


def _print_curve(name, curve) -> None:
    jump = curve.jump()
    peak_hz, peak_m = curve.peak()
    found = ("no jump found" if jump is None else
             f"steepest change ({jump.direction}) at {jump.frequency_hz:.6g} Hz from {jump.from_m:.4e} m "
             f"to {jump.to_m:.4e} m")
    click.echo(f"sweep {name}: peak amplitude {peak_m:.4e} m at {peak_hz:.6g} Hz (largest calm cycle); "
               + found)
    rows = np.unique(np.linspace(0, curve.frequency_hz.size - 1, _TABLE_ROWS).round().astype(int))
    click.echo(f"  {'frequency Hz':>13} {'amplitude m':>12} {'peak m':>12}")
    for j in rows:
        click.echo(f"  {curve.frequency_hz[j]:13.6g} {curve.amplitude_m[j]:12.4e} {curve.peak_m[j]:12.4e}")
