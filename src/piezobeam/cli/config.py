"""``piezobeam config``: show and check system files."""

from __future__ import annotations

import click

from ..system import dumps
from .common import resolve_system, system_argument


@click.group("config")
def command():
    """Inspect system files."""


@command.command("show")
@system_argument
def show(file):
    """Print the fully resolved system FILE (default: the paper's set-up) as TOML, SI units."""
    click.echo(dumps(resolve_system(file)), nl=False)


@command.command("check")
@system_argument
def check(file):
    """Check a system FILE and say whether it is valid."""
    resolve_system(file)
    click.echo(f"{file or 'embedded paper set-up'}: valid")
