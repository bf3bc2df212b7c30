"""``piezobeam rod``: the piezoceramic rod in longitudinal vibration (docs/rod.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from ..errors import ConfigError
from .common import check_outputs, emit_json, json_option, plot_option, quantity, save_figure

if TYPE_CHECKING:
    from ..rod import Rod

__all__ = ["command"]


def _rod(file: str | None) -> Rod:
    """The rod of FILE, or the pic181-rod preset when FILE is omitted."""
    from ..rod import Rod, preset
    from ..system import load

    if file is None:
        return preset("pic181-rod")
    ctx = click.get_current_context(silent=True)
    if ctx is not None:
        ctx.meta["piezobeam.system_file"] = str(file)
    rod = load(file)
    if not isinstance(rod, Rod):
        raise ConfigError("rod", "missing section: not a rod file (a beam file was given)", str(file))
    return rod


_file = click.argument("file", required=False, type=click.Path(dir_okay=False, path_type=None))


@click.group("rod")
def command() -> None:
    """The piezoceramic rod: exact modes, admittance, non-linear sweeps (default: pic181-rod)."""


@command.command("modes")
@_file
@click.option("--count", "-n", type=click.IntRange(1, 200), default=4, show_default=True, help="Number of modes.")
@json_option
@plot_option
def modes(file, count, as_json, plot_path, force) -> None:
    """Exact short-circuit modes of rod FILE."""
    from ..rod import rod_modes

    check_outputs([plot_path], [file] if file else [], force)
    result = rod_modes(_rod(file), n=count)
    if plot_path is not None:
        save_figure(result.plot().figure, plot_path)
    if as_json:
        emit_json(result.to_dict())
        return
    click.echo(f"{'mode':>4}  {'lambda = beta L':>16}  {'f (Hz)':>14}")
    for k, (lam, f) in enumerate(zip(result.lam, result.frequency_hz), start=1):
        click.echo(f"{k:>4}  {lam:>16.10f}  {f:>14.3f}")


@command.command("admittance")
@_file
@click.option("--modes", "-n", "count", type=click.IntRange(2, 400), default=24, show_default=True,
              help="Ritz modes.")
@json_option
@plot_option
def admittance_cmd(file, count, as_json, plot_path, force) -> None:
    """Linear admittance of rod FILE: resonance, anti-resonance and the IEEE coupling factor."""
    from ..rod import admittance

    check_outputs([plot_path], [file] if file else [], force)
    rod = _rod(file)
    result = admittance(rod, modes=count)
    if plot_path is not None:
        save_figure(result.plot().figure, plot_path)
    if as_json:
        emit_json(result.to_dict())
        return
    k = f"k{rod.effect}"
    click.echo(f"resonance      fr = {result.resonance_hz:.3f} Hz")
    click.echo(f"anti-resonance fa = {result.antiresonance_hz:.3f} Hz")
    click.echo(f"{k} from fr, fa (IEEE) = {result.coupling_ieee:.6f}; from the material data = "
               f"{result.coupling_material:.6f}")
    click.echo(f"static capacitance = {result.capacitance_f:.6g} F")


@command.command("sweep")
@_file
@click.option("--voltage", "-U", type=quantity("voltage", 0.0, strictly=True), default="30 V", show_default=True,
              help="Voltage amplitude (V).")
@click.option("--band", nargs=2, type=quantity("frequency", 0.0, strictly=True), default=None,
              help="Frequency band LOW HIGH (default: fr -0.6 % to +0.4 %).")
@click.option("--modes", "-n", "count", type=click.IntRange(1, 50), default=3, show_default=True, help="Ritz modes.")
@click.option("--harmonics", "-H", type=click.IntRange(1, 25), default=5, show_default=True,
              help="Harmonics of the balance.")
@json_option
@plot_option
def sweep_cmd(file, voltage, band, count, harmonics, as_json, plot_path, force) -> None:
    """Non-linear frequency response of rod FILE: sweep up and down, their jumps, the current."""
    from ..rod import rod_modes
    from ..rod.sweep import sweep

    check_outputs([plot_path], [file] if file else [], force)
    rod = _rod(file)
    if band is None:
        fr = rod_modes(rod, n=1).frequency_hz[0]
        band = (0.994 * fr, 1.004 * fr)
    result = sweep(rod, voltage=voltage, band_hz=tuple(band), modes=count, harmonics=harmonics)
    if not result.success:
        click.echo(f"warning: {result.message}", err=True)
    if plot_path is not None:
        save_figure(result.plot().figure, plot_path)
    if as_json:
        emit_json(result.to_dict())
        return
    p = result.path
    click.echo(f"{voltage:g} V, {band[0]:.1f} to {band[1]:.1f} Hz, {p.steps} steps: {result.message}")
    for name, idx in (("sweep up", result.up_index), ("sweep down", result.down_index)):
        if len(idx) == 0:  # the path ended before this sweep had a stable point
            click.echo(f"{name:>10}: no stable state on the path")
            continue
        i = idx[p.amplitude_m[idx].argmax()]
        click.echo(f"{name:>10}: largest amplitude {p.amplitude_m[i] * 1e6:.4f} um at {p.frequency_hz[i]:.2f} Hz, "
                   f"current {result.current_a[i] * 1e3:.4f} mA")
    click.echo(f"largest strain {float(max(p.peak_strain)):.3g}")
