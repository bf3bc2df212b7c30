"""Pieces every command shares: the system argument, option types, outputs, --json, progress."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import click
import numpy as np

from ..errors import ConfigError, PiezobeamError
from ..system import PiezoBeam, default_system, load
from ..system.units import DIMENSIONS, to_si

__all__ = ["system_argument", "json_option", "plot_option", "force_option", "voltages_option", "resolve_system",
           "emit_json", "quantity", "progress", "busy", "check_outputs", "save_figure", "finite_float",
           "whole_number", "hertz", "number"]

# A command function (or a command) that an option decorator returns as it was given.
F = TypeVar("F", bound=Callable[..., Any])


def system_argument(f: F) -> F:
    """Optional FILE argument: a system TOML file; the paper's set-up when omitted."""
    return click.argument("file", required=False, type=click.Path(dir_okay=False, path_type=Path))(f)


def json_option(f: F) -> F:
    return click.option("--json", "as_json", is_flag=True, help="Print machine-readable JSON (docs/json.md).")(f)


def voltages_option(f: F) -> F:
    """--voltage V, repeatable: the voltage amplitudes U0 to solve for."""
    return click.option("--voltage", "voltages", type=quantity("voltage", minimum=0), multiple=True,
                        required=True, help="Voltage amplitude U0, V (repeat for several).")(f)


def _figure_formats() -> dict[str, str]:
    from matplotlib.backend_bases import FigureCanvasBase

    return FigureCanvasBase.get_supported_filetypes()


def figure_path(ctx: click.Context, param: click.Parameter, value: Path | None) -> Path | None:
    """A click callback: ``value`` if its suffix names a figure format matplotlib writes."""
    if value is None:
        return None
    suffix = value.suffix.lower().lstrip(".")
    formats = _figure_formats()
    if suffix not in formats:
        raise click.BadParameter(f"{value}: the name must end in a figure format: "
                                 f"{', '.join('.' + k for k in sorted(formats))}", ctx, param)
    return value


def force_option(f: F) -> F:
    """--force: replace existing output files (an input file is never replaced)."""
    return click.option("--force", is_flag=True,
                        help="Replace existing output files (never an input file).")(f)


def plot_option(f: F) -> F:
    """--plot FILE (a figure format checked at once) and --force."""
    f = click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path),
                     callback=figure_path, help="Write a figure to this PNG (or SVG/PDF) file.")(f)
    return force_option(f)


def check_outputs(outputs: Iterable[str | Path | None], inputs: Iterable[str | Path | None] = (),
                  force: bool = False) -> None:
    """Refuse to write an output that is an input, or that exists without ``force``.

    Called before any computation, so that a refusal costs nothing.

    Raises
    ------
    PiezobeamError
        Naming the file.
    """
    ins = [Path(p) for p in inputs if p is not None]
    for out in (Path(p) for p in outputs if p is not None):
        if any(out.resolve() == p.resolve() or (out.exists() and p.exists() and out.samefile(p))
               for p in ins):
            raise PiezobeamError(f"{out}: is an input of this command; write the output elsewhere")
        if out.is_dir():
            raise PiezobeamError(f"{out}: is a folder; give a file name")
        if not out.parent.is_dir():
            raise PiezobeamError(f"cannot write {out}: the folder {out.parent} does not exist")
        if out.exists() and not force:
            raise PiezobeamError(f"{out}: exists; use --force to replace it")


def save_figure(figure: Any, path: Path) -> None:
    """Save a matplotlib Figure (or the figure of an Axes) to ``path``."""
    figure = getattr(figure, "figure", figure)
    figure.savefig(path, dpi=150)


def finite_float(minimum: float | None = None, strictly: bool = False, maximum: float | None = None) -> FiniteFloat:
    """A click float type that refuses NaN and infinities (and values outside the bounds)."""
    return FiniteFloat(minimum, strictly, maximum)


def whole_number(minimum: int | None = None, maximum: int | None = None) -> WholeNumber:
    """A click integer type that also reads integral numbers written like ``1e10``."""
    return WholeNumber(minimum, maximum)


class WholeNumber(click.ParamType):
    name = "integer"

    def __init__(self, minimum: int | None = None, maximum: int | None = None) -> None:
        self.minimum, self.maximum = minimum, maximum

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int:
        if isinstance(value, int) and not isinstance(value, bool):
            n = value
        else:
            text = str(value).strip()
            try:
                n = int(text)
            except ValueError:
                try:
                    v = float(text)
                except ValueError:
                    self.fail(f"expected a whole number, got {value!r}", param, ctx)
                if not (math.isfinite(v) and v == int(v)):
                    self.fail(f"expected a whole number, got {value!r}", param, ctx)
                n = int(v)
        if self.minimum is not None and n < self.minimum:
            self.fail(f"must be at least {self.minimum}, got {value}", param, ctx)
        if self.maximum is not None and n > self.maximum:
            self.fail(f"must be at most {self.maximum}, got {value}", param, ctx)
        return n


class FiniteFloat(click.ParamType):
    name = "number"

    def __init__(self, minimum: float | None = None, strictly: bool = False, maximum: float | None = None) -> None:
        self.minimum, self.strictly, self.maximum = minimum, strictly, maximum

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        try:
            v = float(value)
        except (TypeError, ValueError):
            self.fail(f"expected a number, got {value!r}", param, ctx)
        if not math.isfinite(v):
            self.fail(f"expected a finite number, got {value!r}", param, ctx)
        if self.minimum is not None and (v < self.minimum or (self.strictly and v == self.minimum)):
            self.fail(f"must be {'greater than' if self.strictly else 'at least'} {self.minimum:g}, got {value}",
                      param, ctx)
        if self.maximum is not None and v > self.maximum:
            self.fail(f"must be at most {self.maximum:g}, got {value}", param, ctx)
        return v


def resolve_system(file: Path | None, convention: str | None = None) -> PiezoBeam:
    """The system of ``file`` (the paper's set-up when None), under ``convention`` if given.

    The file is remembered in the click context, so that a later error about the system
    (a rigid-body mode, say) names it.
    """
    ctx = click.get_current_context(silent=True)
    if ctx is not None and file is not None:
        ctx.meta["piezobeam.system_file"] = str(file)
    system = default_system() if file is None else load(file)
    if not isinstance(system, PiezoBeam):
        raise ConfigError("rod", "a rod file; this command takes a beam (use 'piezobeam rod ...')", str(file))
    if convention is not None:
        system = system.with_convention(convention)
    return system


def _clean(obj: Any) -> Any:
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

    def __init__(self, kind: str, minimum: float | None = None, strictly: bool = False,
                 maximum: float | None = None) -> None:
        self.kind = kind
        self.minimum = minimum
        self.strictly = strictly
        self.maximum = MAXIMA.get(kind) if maximum is None else maximum
        self.name = kind

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            return value
        try:
            v = to_si(value, self.kind)
        except ValueError as err:
            self.fail(str(err), param, ctx)
        if self.minimum is not None and (v < self.minimum or (self.strictly and v == self.minimum)):
            self.fail(f"must be {'greater than' if self.strictly else 'at least'} {self.minimum:g}, got {value}",
                      param, ctx)
        unit = DIMENSIONS[self.kind]
        if self.maximum is not None and abs(v) > self.maximum:
            self.fail(f"{value} is beyond the physical range (at most {self.maximum:g} {unit})", param, ctx)
        tiny = MINIMA.get(self.kind, 0.0)
        if 0 < abs(v) < tiny:
            self.fail(f"{value} is below the physical range (0 or at least {tiny:g} {unit})", param, ctx)
        return v


# Largest magnitude (SI) of an option of each kind: a value beyond is a typing or unit
# error, and solvers fed with it would only overflow.
MAXIMA = {"frequency": 1e9, "voltage": 1e6, "length": 1e4}
# Smallest non-zero magnitude: below it a value underflows in the polynomials of the balance.
MINIMA = {"frequency": 1e-6, "voltage": 1e-12}


def quantity(kind: str, minimum: float | None = None, strictly: bool = False) -> Quantity:
    """A click type reading a number with an optional unit of ``kind`` (system.units.to_si)."""
    return Quantity(kind, minimum, strictly)


@contextmanager
def progress(total: int, description: str, enabled: bool = True) -> Iterator[Callable[..., None]]:
    """A rich progress bar on stderr (elapsed time, a spinner), or a silent stand-in.

    Yields ``advance(n=1)``.  Shown for a single item too, so that a long single run
    shows it is alive; only on a terminal (a redirected stderr gets no bar).
    """
    if not enabled or total < 1 or not sys.stderr.isatty():
        yield lambda n=1: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=Console(stderr=True),
                  transient=True) as bar:
        task = bar.add_task(description, total=total)
        yield lambda n=1: bar.advance(task, n)


@contextmanager
def busy(description: str, enabled: bool = True) -> Iterator[None]:
    """A spinner with the elapsed time on stderr while a computation without progress hook runs."""
    with progress(1, description, enabled) as advance:
        yield
        advance()


def number(value: float, spec: str) -> str:
    """``value`` formatted by ``spec``, or ``n/a`` right-aligned to its width when not finite."""
    if math.isfinite(value):
        return format(value, spec)
    width = spec.split(".")[0]
    return format("n/a", f">{width}") if width.isdigit() else "n/a"


def hertz(value: float, width: int) -> str:
    """A frequency for a table: six decimals, or six significant digits when below 0.01 Hz."""
    return f"{value:{width}.6f}" if value == 0 or abs(value) >= 1e-2 else f"{value:{width}.6e}"
