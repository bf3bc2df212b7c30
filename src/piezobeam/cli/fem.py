"""``piezobeam fem``: the finite-element model of section 6 (modes, forced response)."""

from __future__ import annotations

import click

from ..errors import SolverError
from ..fem import FEModel, amplitude_curve, fe_modes
from .common import (
    F,
    busy,
    check_outputs,
    emit_json,
    hertz,
    json_option,
    number,
    plot_option,
    progress,
    quantity,
    resolve_system,
    save_figure,
    system_argument,
    voltages_option,
)

__all__ = ["command"]


def _elements_option(f: F) -> F:
    return click.option("--elements", type=click.IntRange(min=1), default=None,
                        help="Total number of elements, spread over the segments in proportion to "
                             "length; default: the paper's mesh (3 per patch, 10 elsewhere).")(f)


@click.group("fem")
def command() -> None:
    """Cubic Hermite beam elements on the same enthalpy (independent check of the Ritz model)."""


@command.command("modes")
@system_argument
@_elements_option
@click.option("--count", type=click.IntRange(1, 1000), default=5, show_default=True, help="Number of modes.")
@json_option
@plot_option
def modes(file, elements, count, as_json, plot_path, force) -> None:
    """Natural frequencies of the FE model (short-circuited electrodes)."""
    check_outputs([plot_path], [file], force)
    system = resolve_system(file)
    with busy("FE modes", enabled=not as_json):
        result = fe_modes(FEModel.from_system(system, elements=elements), count=count)
    if not result.success:
        raise SolverError(result.message)
    if plot_path is not None:
        save_figure(result.plot(), plot_path)
    if as_json:
        emit_json(result.to_dict())
        return
    click.echo(f"FE model: {result.elements} elements, {result.model.n} DOFs")
    for k, f in enumerate(result.frequencies_hz, start=1):
        click.echo(f"{k:4d} {hertz(f, 14)} Hz")


@command.command("response")
@system_argument
@click.option("--frequency", type=quantity("frequency", minimum=0, strictly=True), default=None,
              help="Excitation frequency, Hz; default: the FE model's first natural frequency.")
@voltages_option
@click.option("--point", type=quantity("length"), default=None,
              help="Output point x, m or with a unit ('370 mm'); default: the system's.")
@_elements_option
@click.option("--periods", type=click.IntRange(min=1), default=200, show_default=True,
              help="Most periods integrated per run.")
@click.option("--steps", type=click.IntRange(min=8), default=200, show_default=True,
              help="Newmark steps per period.")
@click.option("--richardson/--no-richardson", default=True, show_default=True,
              help="Repeat with twice the steps and extrapolate to dt -> 0.")
@click.option("--convention", type=click.Choice(["consistent", "paper"]), default=None,
              help="Read the non-linear parameters under this convention (default: the file's).")
@json_option
@plot_option
def response(file, frequency, voltages, point, elements, periods, steps, richardson, convention,
             as_json, plot_path, force) -> None:
    """Steady-state response by Newmark time integration of the non-linear FE model.

    Prints the fundamental amplitude at the point, the peak deflection, the 2nd and 3rd
    harmonics, the peak ceramic strain and whether the integration settled.
    """
    check_outputs([plot_path], [file], force)
    system = resolve_system(file, convention)
    if point is not None:
        point = system.check_point(point, "--point")
    model = FEModel.from_system(system, elements=elements)
    with progress(len(voltages), "time integration", enabled=not as_json) as advance:
        results = amplitude_curve(model, frequency_hz=frequency, voltages=voltages, point=point, periods=periods,
                                  steps_per_period=steps, richardson=richardson, progress=advance)
    for r in results:
        if not r.success:
            raise SolverError(f"at {r.voltage_v:g} V, {r.frequency_hz:g} Hz: {r.message}")
    points = [r.to_dict() for r in results]
    if plot_path is not None:
        _plot(results, plot_path)
    if as_json:
        emit_json({"points": points, "elements": model.mesh.n_elements, "point_m": results[0].point,
                   "convention": system.convention})
        return
    _print(model, system, results)


def _print(model, system, results) -> None:
    first = results[0]
    click.echo(f"FE model: {model.mesh.n_elements} elements, x = {first.point:g} m, "
               f"{first.frequency_hz:.6g} Hz, convention {system.convention}")
    click.echo(f"{'voltage V':>10} {'amplitude m':>12} {'peak m':>11} {'2nd m':>10} {'3rd m':>10} "
               f"{'peak strain':>11} {'step error m':>12}  state")
    for r in results:
        state = "settled" if r.settled else f"not settled ({r.periods} periods)"
        click.echo(f"{r.voltage_v:10.4g} {number(r.amplitude_m, '12.5e')} {number(r.peak_m, '11.4e')} "
                   f"{number(r.harmonics['2'], '10.3e')} {number(r.harmonics['3'], '10.3e')} "
                   f"{number(r.peak_strain, '11.3e')} {number(r.time_step_error_m, '12.2e')}  {state}")
    notes = {r.message for r in results if r.message and r.message != "settled"}
    for note in sorted(notes):
        click.echo(f"note: {note}")


def _plot(results, path) -> None:
    if len(results) == 1:
        save_figure(results[0].plot_overview(), path)
        return
    from ..fem.plots import plot_amplitudes

    ax = plot_amplitudes([r.voltage_v for r in results], [r.amplitude_m for r in results],
                         marker="o", ms=4)
    ax.set_title(f"FE response at {results[0].frequency_hz:.5g} Hz, x = {results[0].point:g} m")
    save_figure(ax, path)
