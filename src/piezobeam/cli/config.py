"""``piezobeam config``: show and check system files."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from ..system import PiezoBeam, dumps, load
from .common import resolve_system, system_argument

if TYPE_CHECKING:
    from ..rod import Rod


@click.group("config")
def command() -> None:
    """Inspect system files."""


@command.command("show")
@system_argument
@click.option("--preset", default=None, help="Show an embedded system instead: pic181-rod.")
def show(file, preset) -> None:
    """Print the fully resolved system FILE (default: the paper's set-up) as TOML, SI units."""
    if preset is not None:
        from ..rod import dumps_rod
        from ..rod import preset as rod_preset

        click.echo(dumps_rod(rod_preset(preset)), nl=False)
        return
    system = _any_system(file)
    if isinstance(system, PiezoBeam):
        click.echo(dumps(system), nl=False)
    else:
        from ..rod import dumps_rod

        click.echo(dumps_rod(system), nl=False)


def _any_system(file: Path | None) -> PiezoBeam | Rod:
    """The beam or rod of FILE (the paper's set-up when omitted)."""
    return resolve_system(None) if file is None else load(file)


@command.command("check")
@system_argument
def check(file) -> None:
    """Check a system FILE (a beam or a rod) and say whether it is valid."""
    _any_system(file)
    click.echo(f"{file or 'embedded paper set-up'}: valid")
