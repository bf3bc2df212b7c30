"""``piezobeam rom``: the Ritz model of a system (section 4.2) as a reduced-model file."""

from __future__ import annotations

from pathlib import Path

import click

from .common import check_outputs, emit_json, json_option, quantity, resolve_system, system_argument

__all__ = ["command"]


@click.group("rom")
def command() -> None:
    """Reduced-order (Ritz) models of a system (docs/reduced-model.md)."""


@command.command("export")
@system_argument
@click.option("--modes", type=click.IntRange(1, 50), default=1, show_default=True,
              help="Number of shape functions (modes 1..N).")
@click.option("--point", type=quantity("length"), default=None,
              help="Reporting point x, m or with a unit ('370 mm'); default: the system's.")
@click.option("--basis", type=click.Choice(["piezo", "bare"]), default="piezo", show_default=True,
              help="Shape functions: exact modes of the patched beam or of the bare beam.")
@click.option("--convention", type=click.Choice(["consistent", "paper"]), default=None,
              help="Read the material parameters under this convention (default: the file's).")
@click.option("--out", "out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="Reduced-model file to write (TOML).")
@click.option("--force", is_flag=True, help="Overwrite --out if it exists.")
@json_option
def export(file, modes, point, basis, convention, out, force, as_json) -> None:
    """Write the N-mode Ritz model of system FILE (default: the paper's set-up) to --out.

    The file holds M, D, K, Phi(point) and the tensors of eq. (25) expanded into monomial
    terms; every command that reads a reduced-model file gives the same results with it.
    """
    from ..mhb.models.file import export_reduced_model
    from ..rom import reduced_model

    check_outputs([out], [file], force=True)  # the input and a missing folder; an existing --out below
    system = resolve_system(file, convention)
    x = system.check_point(system.default_point if point is None else point)
    if out.exists() and not force:
        raise click.UsageError(f"{out} exists; pass --force to overwrite it")
    rom = reduced_model(system, modes=range(modes), basis=basis)
    title = f"from {file}" if file is not None else "from the paper's set-up (von Wagner & Hagedorn 2002)"
    result = export_reduced_model(rom, x, out, overwrite=force, title=title)
    if as_json:
        emit_json(result.to_dict() | {"modes": modes, "basis": basis, "convention": system.convention,
                                      "system": str(file) if file is not None else "default"})
        return
    click.echo(f"{result.path}: {result.n} coordinates, {result.terms} internal-force terms, "
               f"{result.excitation} excitation terms, output = w({x:g} m)")
