"""``piezobeam harmonics``: steady-state harmonics of raw time records."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from ..records import REFERENCES, extract_harmonics, read_records
from .common import check_outputs, emit_json, json_option, plot_option, quantity

__all__ = ["command"]


@click.command("harmonics")
@click.argument("records", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--harmonics", "count", type=click.IntRange(1, 100), default=3, show_default=True,
              help="Highest harmonic H extracted (0..H).")
@click.option("--reference", type=click.Choice(REFERENCES), default="auto", show_default=True,
              help="Phases relative to the drive channel, to the record's t = 0, or auto (the drive "
                   "where there is one).")
@click.option("--tol", type=click.FloatRange(0, 1, min_open=True, max_open=True), default=1e-3,
              show_default=True, help="Relative settling tolerance on the harmonics (besides the noise).")
@click.option("--min-periods", type=click.IntRange(2, None), default=4, show_default=True,
              help="Fewest whole periods a steady-state fit may use.")
@click.option("--point", type=quantity("length", minimum=0), help="Measurement point for records that state none.")
@click.option("--unit", default="mm", show_default=True, help="Length unit of the amplitudes written and printed.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path),
              help="Write the table as a measurement CSV that 'piezobeam identify' reads.")
@click.option("--sweep", is_flag=True,
              help="Each record is one continuous sine sweep (with its drive channel): harmonics per drive "
                   "cycle, the jump and the peak (docs/records.md).")
@click.option("--discard", type=click.FloatRange(0, None), default=0.0, show_default=True, metavar="SECONDS",
              help="With --sweep: time at the start of each record left out (the dwell before the sweep).")
@json_option
@plot_option
def command(records, count, reference, tol, min_periods, point, unit, out, sweep, discard, as_json, plot_path,
            force) -> None:
    """Extract the steady-state harmonics of the time RECORDS (CSV or HDF5 files, directories).

    The transient of every record is found and discarded; the harmonics 0..H of the
    displacement are fitted over whole periods, with phases relative to the drive
    (docs/records.md).
    """
    from ..identify.data import unit_factor

    check_outputs([out, plot_path], records, force)

    factor = 1.0 / unit_factor(unit, "amplitude")
    if sweep:
        return _sweeps(read_records(*records, point=point), count, discard, out, plot_path, as_json, factor, unit)
    table = extract_harmonics(read_records(*records, point=point), harmonics=count, reference=reference,
                              tol=tol, min_periods=min_periods)
    if out is not None:
        table.to_csv(out, unit=unit)
    if plot_path is not None:
        ax = table.plot()
        ax.figure.savefig(plot_path, dpi=120, bbox_inches="tight")
    if as_json:
        emit_json(table.to_dict())
        return
    for line in table.warnings:
        click.echo(f"warning: {line}", err=True)
    _print(table, factor, unit)
    if out is not None:
        click.echo(f"wrote {len(table)} row(s) to {out}")


def _print(table, factor, unit) -> None:
    click.echo(table.message)
    head = f"{'record':<28} {'U0 V':>8} {'f Hz':>10} {'mean':>10}"
    head += "".join(f" {'A' + str(k):>10} {'phi' + str(k):>7}" for k in range(1, table.harmonics + 1))
    click.echo(f"amplitudes in {unit}, phases in rad; per record: noise, drift, periods used/discarded")
    click.echo(head + f" {'drift':>8} {'periods':>9}")
    for r in table.rows:
        name = Path(r.source).name + ("" if r.step is None else f"#{r.step}")
        cells = f"{name[-28:]:<28} {r.voltage:8.4g} {r.frequency_hz:10.6g} {_num(r.amplitude[0] * factor, 10)}"
        for k in range(1, table.harmonics + 1):
            cells += f" {_num(r.amplitude[k] * factor, 10)} {_num(r.phase[k], 7, '.3f')}"
        flag = "" if r.settled else "  NOT SETTLED"
        click.echo(cells + f" {_num(r.drift, 8, '.1e')} {r.periods_used:>4}/{r.periods_discarded:<4}{flag}")
    for r in table.rows:
        se = ", ".join(f"{_num(r.amplitude_se[k] * factor, 0, '.2e').strip()}" for k in range(table.harmonics + 1))
        click.echo(f"  {Path(r.source).name}{'' if r.step is None else '#' + str(r.step)}: noise sd "
                   f"{r.noise:.3e} {_si(r.quantity)}; standard errors (0..H, {unit}) {se}")


def _sweeps(records, count, discard, out, plot_path, as_json, factor, unit) -> None:
    """``--sweep``: one continuous sweep per record."""
    from ..errors import PiezobeamError
    from ..records.sweep import extract_sweep

    if out is not None or plot_path is not None:
        raise PiezobeamError("--sweep prints the sweeps (or --json); --out and --plot are for stepped records")
    sweeps = [extract_sweep(r, harmonics=count, discard_s=discard) for r in records.records]
    if as_json:
        emit_json({"sweeps": [s.to_dict() for s in sweeps]})
        return
    for s in sweeps:
        jump = "no jump" if s.jump_hz is None else f"jump at {s.jump_hz[0]:.6g} Hz"
        click.echo(f"{s.source}: sweep {s.direction}, {s.frequency_hz.size} windows "
                   f"{s.frequency_hz.min():.6g} to {s.frequency_hz.max():.6g} Hz; {jump}; peak "
                   f"{s.peak_m[0] * factor:.5g} {unit} at {s.peak_hz[0]:.6g} Hz")


def _num(value, width, spec=".4e") -> str:
    return f"{'-':>{width}}" if not np.isfinite(value) else f"{value:{width}{spec}}"


def _si(quantity: str) -> str:
    from ..records import QUANTITIES

    return QUANTITIES[quantity][1]
