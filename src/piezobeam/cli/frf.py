"""``piezobeam frf``: frequency response with all branches and the jumps.

Without --harmonics: the single-harmonic polynomial (31) of one mode.  With --harmonics
(or --modes, --fem, a reduced-model file): the multi-harmonic balance continued through the
band (:func:`piezobeam.mhb.frequency_response`).
"""

from __future__ import annotations

import math
from typing import Any

import click
import numpy as np

from ..errors import PiezobeamError
from ..hb import frequency_response
from . import response as _response
from .common import busy, check_outputs, emit_json, json_option, plot_option, quantity, save_figure, system_argument
from .response import header, mode_options, setup_mode
from .steady import (
    DEFAULT_HARMONICS,
    harmonics_option,
    model_options,
    path_json,
    print_path,
    require_points,
    steady_setup,
    warn_if_ended_early,
)

__all__ = ["command"]


@click.command("frf")
@system_argument
@click.option("--voltage", type=quantity("voltage", minimum=0), required=True, help="Voltage amplitude U0, V.")
@click.option("--band", nargs=2, type=quantity("frequency", minimum=0, strictly=True), default=None,
              metavar="FMIN FMAX", help="Frequency band, Hz; default: +-10 % around the mode.")
@click.option("--points", type=click.IntRange(2, 100_000), default=400, show_default=True,
              help="Frequencies in the band.")
@mode_options
@harmonics_option()
@model_options
@click.option("--jumps", "jumps_wanted", is_flag=True,
              help="With the continuation: where a slow sweep lands after each fold (time integration "
                   "from the fold, refined on the balance; not for --fem).")
@json_option
@plot_option
@click.pass_context
def command(ctx, file, voltage, band, points, point, mode, convention, strain_limit, harmonics, modes, fem,
            elements, jumps_wanted, as_json, plot_path, force) -> None:
    """Frequency response of mode K: every branch, its stability and the jump frequencies.

    Amplitudes are those of the fundamental harmonic at the point; jumps are the vertical
    tangents of the amplitude-parametrised response curve.

    With --harmonics H (or 'auto'), --modes N, --fem or a reduced-model FILE the response is
    continued through the band by the multi-harmonic balance (harmonics 0..H, default 5),
    with Hill stability and the bifurcations on the path.
    """
    check_outputs([plot_path], [file], force)
    if band is not None and not band[0] < band[1]:
        raise PiezobeamError(f"--band: FMIN must be below FMAX, got {band[0]:g} Hz and {band[1]:g} Hz")
    from ..mhb.models import is_reduced_model_file

    if harmonics is not None or modes is not None or fem or elements is not None or (
            file is not None and is_reduced_model_file(file)):
        if ctx.get_parameter_source("points") is click.core.ParameterSource.COMMANDLINE:
            raise PiezobeamError("--points: the continuation chooses its own points; drop --points "
                                 "(it applies to the single-harmonic polynomial only)")
        _continued(file, voltage, band, point, mode, convention, strain_limit, harmonics, modes, fem, elements,
                   as_json, plot_path, jumps_wanted)
        return
    system, setup = setup_mode(file, convention, mode, point)
    f0 = setup.natural_frequency_hz
    fmin, fmax = (0.9 * f0, 1.1 * f0) if band is None else band
    grid_hz = np.linspace(fmin, fmax, points)
    with busy("frequency response", enabled=not as_json):
        result = frequency_response(
            setup.oscillator, voltage=voltage, band_hz=grid_hz,
            shape_at_point=setup.shape_at_point, strain_per_unit_p=setup.strain_per_unit_p,
            strain_limit=strain_limit, amplitude_label=f"amplitude at x = {setup.point:g} m (m)")
    if plot_path is not None:
        save_figure(result.plot(), plot_path)
    jumps = result.jumps
    count = result.states.count
    if as_json:
        emit_json(result.to_dict() | {"mode": setup.mode + 1, "convention": system.convention,
                                      "point_m": setup.point, "natural_frequency_hz": f0})
        return
    _print(setup, system, result, count, jumps, voltage)


def _print(setup, system, result, count, jumps, voltage) -> None:
    click.echo(f"{header(setup, system)}, U0 = {voltage:g} V")
    A = result.amplitude_at_point
    peak = np.nanmax(np.where(np.isfinite(A), A, np.nan)) if np.isfinite(A).any() else float("nan")
    if math.isfinite(peak):
        i = np.nanargmax(np.nanmax(np.where(np.isfinite(A), A, -1.0), axis=1))
        click.echo(f"largest amplitude {peak:.4e} m at {result.frequency_hz[i]:.6g} Hz; "
                   f"up to {int(count.max())} steady states per frequency")
    if not result.states.success:
        click.echo(f"warning: {result.states.message}")
    if not jumps:
        click.echo("no jumps in the band")
    for j in jumps:
        click.echo(f"jump {j.direction:4s} at {j.frequency_hz:.6g} Hz: {j.from_m:.4e} m -> "
                   f"{j.to_m:.4e} m (sweeping {j.sweep})")


def _continued(file, voltage, band, point, mode, convention, strain_limit, harmonics, modes, fem, elements,
               as_json, plot_path, jumps_wanted=False) -> None:
    from ..mhb import frequency_response as continued_response

    setup = steady_setup(file, mode=mode, modes=modes, fem=fem, elements=elements, point=point,
                         convention=convention, mode_oscillator=_response.mode_oscillator)
    f0 = setup.natural_frequency_hz
    band = (0.9 * f0, 1.1 * f0) if band is None else band
    H = DEFAULT_HARMONICS if harmonics is None else harmonics
    with busy("continuation", enabled=not as_json):
        path = continued_response(setup.model, voltage=voltage, band_hz=band, harmonics=H)
    require_points(path)
    jumps, computed = _sweep_jumps(path, setup.model, as_json) if jumps_wanted else ([], False)
    if plot_path is not None:
        save_figure(path.plot(), plot_path)
    if as_json:
        emit_json(path_json(path, setup, strain_limit) | {"band_hz": list(band), "jumps": jumps,
                                                          "jumps_computed": computed})
        return
    print_path(path, setup, strain_limit)
    for j in jumps:
        click.echo(f"jump {j['direction']:4s} at {j['frequency_hz']:.6g} Hz: {j['from_m']:.4e} m -> "
                   f"{j['to_m']:.4e} m (sweeping {j['sweep']}; by time integration)")
    if jumps_wanted and not computed:
        click.echo("jump destinations: not computed for a sparse (FE) model (time integration too slow)")
    warn_if_ended_early(path)


def _sweep_jumps(path: Any, model: Any, as_json: bool) -> tuple[list[dict[str, Any]], bool]:
    """The jumps of slow sweeps at the path's folds (time integration from each fold), and whether computed."""
    from ..mhb import jump_destinations
    from ..mhb.model import is_sparse_model

    if is_sparse_model(model):
        return [], False
    with busy("jump destinations", enabled=not as_json):
        return [j.to_dict() for j in jump_destinations(path, model)], True
