"""``piezobeam synth``: synthetic measurement files from a system."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from ..errors import PiezobeamError
from ..identify import synthesize, write_csv
from ..identify.data import unit_factor
from .common import busy, check_outputs, finite_float, force_option, quantity, resolve_system, system_argument

__all__ = ["command"]


@click.command("synth")
@system_argument
@click.option("--voltage-range", nargs=2, type=quantity("voltage", minimum=0), required=True,
              metavar="VMIN VMAX", help="Voltage amplitudes from VMIN to VMAX, V.")
@click.option("--count", type=click.IntRange(1, 1_000_000), default=20, show_default=True,
              help="Number of voltages.")
@click.option("--frequency", type=quantity("frequency", minimum=0, strictly=True), metavar="HZ",
              help="Excitation frequency (a backbone: picks the nearest mode).")
@click.option("--mode", type=click.IntRange(1, 50), help="Mode K (1 = first); default 1.")
@click.option("--kind", type=click.Choice(["amplitude", "backbone"]), default="amplitude",
              show_default=True, help="Amplitude vs voltage at a fixed frequency, or the resonance backbone.")
@click.option("--noise", type=finite_float(minimum=0, maximum=0.99), default=0.01,
              show_default=True, help="Relative standard deviation of the amplitude noise, 0 <= NOISE <= 0.99.")
@click.option("--seed", type=int, default=None, help="Seed of the noise.")
@click.option("--point", type=quantity("length", minimum=0),
              help="Measurement point (default: the system's, else the free end).")
@click.option("--convention", type=click.Choice(["consistent", "paper"]),
              help="Override the system file's convention.")
@click.option("--amplitude-unit", default="mm", show_default=True,
              help="Length unit of the amplitudes (mm, um, m ...).")
@click.option("--label", default="",
              help="Curve label written in the curve column (default e.g. amplitude-mode1-15.42Hz).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="CSV file to write.")
@force_option
def command(file, voltage_range, count, frequency, mode, kind, noise, seed, point, convention,
            amplitude_unit, label, out, force) -> None:
    """Write a synthetic measurement file of the system FILE (default: the paper's set-up).

    The voltage is stepped up from VMIN to VMAX and the stable steady state nearest the
    previous one is recorded (a backbone records the resonance peak and its frequency).
    """
    check_outputs([out], [file], force)
    if frequency is not None and mode is not None and kind == "amplitude":
        raise PiezobeamError("give either --frequency or --mode, not both")
    vmin, vmax = voltage_range
    if vmax < vmin:
        raise PiezobeamError(f"--voltage-range: VMAX ({vmax:g} V) is below VMIN ({vmin:g} V)")
    try:
        unit_factor(amplitude_unit, "amplitude")
    except PiezobeamError as err:
        raise PiezobeamError(f"--amplitude-unit: {err}") from None
    system = resolve_system(file, convention)
    if point is not None:
        system.check_point(point, "--point")
    with busy("synthetic curve"):
        curve = synthesize(system, np.linspace(vmin, vmax, count), frequency_hz=frequency, point=point, noise=noise,
                           seed=seed, kind=kind, mode=mode, label=label)
    comment = (f"synthetic {kind} curve of {file or 'the paper set-up'} ({system.convention} "
               f"convention), mode {curve.mode}, relative noise {noise:g}, seed {seed}")
    write_csv(out, curve, amplitude_unit=amplitude_unit, comment=comment)
    f = curve.frequency_hz
    where = f"{f[0]:.6g} Hz" if kind == "amplitude" else f"peaks {f.min():.6g}-{f.max():.6g} Hz"
    click.echo(f"wrote {len(curve)} points ({kind}, mode {curve.mode}, {where}, "
               f"x = {curve.point[0]:g} m) to {out}")
