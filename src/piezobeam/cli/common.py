"""Pieces every command shares: the system argument, --json output, errors, progress."""

from __future__ import annotations

import json
import math
import sys
from contextlib import contextmanager
from pathlib import Path

import click
import numpy as np

from ..errors import PiezobeamError
from ..system import PiezoBeam, default_system, load
from ..system.units import to_si

__all__ = ["system_argument", "json_option", "plot_option", "voltages_option", "resolve_system", "emit_json",
           "quantity", "progress"]


def system_argument(f):
    """Optional FILE argument: a system TOML file; the paper's set-up when omitted."""
    return click.argument("file", required=False, type=click.Path(dir_okay=False, path_type=Path))(f)


def json_option(f):
    return click.option("--json", "as_json", is_flag=True, help="Print machine-readable JSON (docs/json.md).")(f)


def voltages_option(f):
    """--voltage V, repeatable: the voltage amplitudes U0 to solve for."""
    return click.option("--voltage", "voltages", type=quantity("voltage", minimum=0), multiple=True,
                        required=True, help="Voltage amplitude U0, V (repeat for several).")(f)


def plot_option(f):
    return click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path),
                        help="Write a figure to this PNG (or SVG/PDF) file.")(f)


def resolve_system(file: Path | None, convention: str | None = None) -> PiezoBeam:
    system = default_system() if file is None else load(file)
    if convention is not None:
        system = system.with_convention(convention)
    return system


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def emit_json(data: dict) -> None:
    """Print ``data`` as JSON (NaN and inf become null)."""
    click.echo(json.dumps(_clean(data), indent=2))


class Quantity(click.ParamType):
    """A command-line number with an optional unit, e.g. ``370 mm`` or ``0.37``."""

    def __init__(self, kind: str, minimum: float | None = None, strictly: bool = False):
        self.kind = kind
        self.minimum = minimum
        self.strictly = strictly
        self.name = kind

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        try:
            v = to_si(value, self.kind)
        except ValueError as err:
            self.fail(str(err), param, ctx)
        if self.minimum is not None and (v < self.minimum or (self.strictly and v == self.minimum)):
            self.fail(f"must be {'greater than' if self.strictly else 'at least'} {self.minimum:g}, got {value}",
                      param, ctx)
        return v


def quantity(kind: str, minimum: float | None = None, strictly: bool = False) -> Quantity:
    return Quantity(kind, minimum, strictly)


@contextmanager
def progress(total: int, description: str, enabled: bool = True):
    """A rich progress bar on stderr, or a silent stand-in; yields ``advance(n=1)``."""
    if not enabled or total <= 1:
        yield lambda n=1: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(description, total=total)
        yield lambda n=1: bar.advance(task, n)
