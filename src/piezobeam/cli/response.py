"""``piezobeam response``: steady states at one frequency and given voltages.

Without --harmonics: the single-harmonic polynomial (31) of one mode at each voltage.  With
--harmonics (or --modes, --fem, a reduced-model file): the multi-harmonic balance continued in
voltage from rest up to the largest voltage (:func:`piezobeam.mhb.voltage_response`), and
every state of that path at each given voltage.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import click
import numpy as np

from ..errors import PiezobeamError
from ..hb import amplitude_vs_voltage, harmonic_balance
from ..hb.mode import MAX_MODE, mode_oscillator
from .common import (
    F,
    busy,
    check_outputs,
    emit_json,
    finite_float,
    json_option,
    number,
    plot_option,
    quantity,
    resolve_system,
    save_figure,
    system_argument,
    voltages_option,
)
from .steady import (
    DEFAULT_HARMONICS,
    harmonics_option,
    model_options,
    path_json,
    print_path,
    require_points,
    states_at,
    steady_setup,
    warn_if_ended_early,
)

if TYPE_CHECKING:
    from pathlib import Path

    from ..hb.mode import ModeOscillator
    from ..system import PiezoBeam

__all__ = ["command", "mode_options", "setup_mode"]


def mode_options(f: F) -> F:
    """--point, --mode, --convention and --strain-limit, shared with ``frf``."""
    f = click.option("--strain-limit", type=finite_float(minimum=0, strictly=True), default=1e-4,
                     show_default=True,
                     help="Peak ceramic strain beyond which the material law is extrapolated.")(f)
    f = click.option("--convention", type=click.Choice(["consistent", "paper"]), default=None,
                     help="Read the non-linear parameters under this convention (default: the file's).")(f)
    f = click.option("--mode", type=click.IntRange(1, MAX_MODE), default=1, show_default=True,
                     help="Mode number K (1-based) whose single-mode equation (26) is solved.")(f)
    f = click.option("--point", type=quantity("length"), default=None,
                     help="Reporting point x, m or with a unit ('370 mm'); default: the system's.")(f)
    return f


def setup_mode(file: Path | None, convention: str | None, mode: int,
               point: float | None) -> tuple[PiezoBeam, ModeOscillator]:
    """The system and the ModeOscillator of mode K (1-based) at the point."""
    system = resolve_system(file, convention)
    return system, mode_oscillator(system, mode - 1, point)


def header(setup: ModeOscillator, system: PiezoBeam) -> str:
    return (f"mode {setup.mode + 1} (linear {setup.natural_frequency_hz:.6g} Hz), x = {setup.point:g} m, "
            f"convention {system.convention}")


_fmt = number


def _print_points(points, strain_limit) -> None:
    click.echo(f"{'voltage V':>10} {'frequency Hz':>13} {'amplitude m':>12} {'stability':>9} {'peak strain':>12}")
    for p in points:
        if len(p["amplitude_m"]) == 0:
            click.echo(f"{p['voltage_v']:10.4g} {p['frequency_hz']:13.6g}   no bounded single-harmonic "
                       "steady state (the response runs away)")
        for j, (a, st, s) in enumerate(zip(p["amplitude_m"], p["stable"], p["peak_strain"])):
            s = math.nan if s is None else s
            lead = f"{p['voltage_v']:10.4g} {p['frequency_hz']:13.6g}" if j == 0 else " " * 24
            flag = " (extrapolated)" if math.isfinite(s) and s > strain_limit else ""
            click.echo(f"{lead} {a:12.4e} {'stable' if st else 'unstable':>9} {_fmt(s, '12.3e')}{flag}")


@click.command("response")
@system_argument
@click.option("--frequency", type=quantity("frequency", minimum=0, strictly=True), default=None,
              help="Excitation frequency, Hz; default: the linear natural frequency of the mode.")
@voltages_option
@mode_options
@harmonics_option()
@model_options
@json_option
@plot_option
def command(file, frequency, voltages, point, mode, convention, strain_limit, harmonics, modes, fem, elements,
            as_json, plot_path, force) -> None:
    """Steady-state response of mode K at one frequency (single-harmonic balance, eq. 31).

    Prints every steady state (all branches, ascending): the fundamental-harmonic amplitude
    at the point, its stability and the peak strain in the ceramic.

    With --harmonics H (or 'auto'), --modes N, --fem or a reduced-model FILE the states are
    continued in voltage from rest to the largest voltage by the multi-harmonic balance
    (harmonics 0..H, default 5; Hill stability, bifurcations), and every state of the path at
    each given voltage is printed.
    """
    check_outputs([plot_path], [file], force)
    from ..mhb.models import is_reduced_model_file

    if harmonics is not None or modes is not None or fem or elements is not None or (
            file is not None and is_reduced_model_file(file)):
        _continued(file, frequency, voltages, point, mode, convention, strain_limit, harmonics, modes, fem,
                   elements, as_json, plot_path)
        return
    system, setup = setup_mode(file, convention, mode, point)
    hz = setup.natural_frequency_hz if frequency is None else frequency
    omega = 2 * math.pi * hz
    osc = setup.oscillator
    kw = dict(shape_at_point=setup.shape_at_point, strain_per_unit_p=setup.strain_per_unit_p)
    states = harmonic_balance(osc, omega=omega, voltage=np.asarray(voltages, float), **kw)  # vectorised: ms
    points = states.records()
    if plot_path is not None:
        _plot(setup, omega, voltages, points, strain_limit, plot_path)
    if as_json:
        core = {"success": bool(np.all(states.success)), "status": states.status.value, "message": states.message}
        emit_json({**core, "voltages": len(points), "points": points, "mode": setup.mode + 1,
                   "convention": system.convention, "point_m": setup.point,
                   "natural_frequency_hz": setup.natural_frequency_hz, "strain_limit": strain_limit})
        return
    click.echo(header(setup, system))
    _print_points(points, strain_limit)


def _plot(setup, omega, voltages, points, strain_limit, path) -> None:
    top = max(voltages)
    sweep = np.linspace(0.0, top if top > 0 else 1.0, 301)
    result = amplitude_vs_voltage(setup.oscillator, omega=omega, voltages=sweep, shape_at_point=setup.shape_at_point,
                                  strain_per_unit_p=setup.strain_per_unit_p, strain_limit=strain_limit,
                                  amplitude_label=f"amplitude at x = {setup.point:g} m (m)")
    ax = result.plot()
    for p in points:
        ax.plot([p["voltage_v"]] * len(p["amplitude_m"]), p["amplitude_m"], "o", color="C3", ms=4)
    save_figure(ax, path)


def _continued(file, frequency, voltages, point, mode, convention, strain_limit, harmonics, modes, fem, elements,
               as_json, plot_path) -> None:
    from ..mhb import voltage_response

    setup = steady_setup(file, mode=mode, modes=modes, fem=fem, elements=elements, point=point,
                         convention=convention, mode_oscillator=mode_oscillator)
    hz = setup.natural_frequency_hz if frequency is None else frequency
    top = max(voltages)
    if top <= 0:
        raise PiezobeamError("--voltage: the continuation in voltage needs a voltage above 0 V")
    H = DEFAULT_HARMONICS if harmonics is None else harmonics
    with busy("continuation in voltage", enabled=not as_json):
        path = voltage_response(setup.model, frequency_hz=hz, voltage_max=top, harmonics=H)
        require_points(path)
        points = states_at(path, setup, voltages)
    if plot_path is not None:
        ax = path.plot()
        for p in points:
            ax.plot([p["voltage_v"]] * len(p["amplitude_m"]), p["amplitude_m"], "o", color="C3", ms=4)
        save_figure(ax, plot_path)
    if as_json:
        emit_json(path_json(path, setup, strain_limit) | {"points": points, "frequency_hz": hz})
        return
    print_path(path, setup, strain_limit)
    click.echo(f"{'voltage V':>10} {'frequency Hz':>13} {'amplitude m':>12} {'peak m':>12} {'stability':>9} "
               f"{'peak strain':>12}")
    for p in points:
        if not p["amplitude_m"]:
            click.echo(f"{p['voltage_v']:10.4g} {p['frequency_hz']:13.6g}   not on the continued path")
        for j, (a, pk, st, s) in enumerate(zip(p["amplitude_m"], p["peak_m"], p["stable"], p["peak_strain"])):
            lead = f"{p['voltage_v']:10.4g} {p['frequency_hz']:13.6g}" if j == 0 else " " * 24
            flag = " (extrapolated)" if math.isfinite(s) and s > strain_limit else ""
            click.echo(f"{lead} {a:12.4e} {pk:12.4e} {'stable' if st else 'unstable':>9} {_fmt(s, '12.3e')}{flag}")
    warn_if_ended_early(path)
