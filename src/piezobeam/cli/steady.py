"""What ``frf``, ``response`` and ``backbone`` share when they run the steady-state engine.

The model (the single-mode equation (26), the n-mode Ritz model, the finite elements, or
a reduced-model file), the --harmonics option, the JSON of a path and its text summary.
The numerics are :mod:`piezobeam.mhb`'s; this module only chooses and describes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click
import numpy as np

from ..errors import PiezobeamError, SolverError
from .common import F, number, resolve_system

if TYPE_CHECKING:
    from ..mhb import Balance, SteadyModel

__all__ = ["harmonics_option", "model_options", "SteadySetup", "steady_setup", "path_json", "print_path",
           "warn_if_ended_early", "require_points", "states_at", "DEFAULT_HARMONICS"]

DEFAULT_HARMONICS = 5


class Harmonics(click.ParamType):
    """H >= 1, or ``auto``."""

    name = "H|auto"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int | str:
        if isinstance(value, int) and not isinstance(value, bool):
            n = value
        elif str(value).strip().lower() == "auto":
            return "auto"
        else:
            try:
                n = int(str(value).strip())
            except ValueError:
                self.fail(f"expected a whole number of harmonics or 'auto', got {value!r}", param, ctx)
        if not 1 <= n <= 25:
            self.fail(f"the number of harmonics must be from 1 to 25, got {value}", param, ctx)
        return n


def harmonics_option(default: int | str | None = None,
                     text: str = "Harmonics 0..H of the multi-harmonic balance, or 'auto'.") -> Callable[[F], F]:
    return click.option("--harmonics", type=Harmonics(), default=default, help=text)


def model_options(f: F) -> F:
    """--modes N and --fem [--elements E]: the larger models of a system file."""
    f = click.option("--elements", type=click.IntRange(min=1), default=None,
                     help="With --fem: total number of elements (default: the paper's mesh).")(f)
    f = click.option("--fem", is_flag=True, default=False,
                     help="Use the finite-element model (all DOFs) instead of the Ritz model.")(f)
    f = click.option("--modes", type=click.IntRange(1, 50), default=None,
                     help="Use the coupled N-mode Ritz model (eq. 25) instead of the single-mode equation.")(f)
    return f


@dataclass(frozen=True)
class SteadySetup:
    """The model the engine solves and what the output says about it.

    ``mode`` is 0-based; ``strain_per_peak`` turns a path's peak displacement into the peak
    ceramic strain when the model itself has no ``peak_strain`` (the single-mode equation).
    """

    model: SteadyModel
    kind: str                  # "mode", "ritz", "fem" or "file"
    description: str
    mode: int
    natural_frequency_hz: float
    point: float | None
    convention: str | None
    source: str
    strain_per_peak: float = math.nan

    def to_dict(self) -> dict:
        return {"model": self.kind, "model_description": self.description, "mode": self.mode + 1,
                "natural_frequency_hz": self.natural_frequency_hz, "point_m": self.point,
                "convention": self.convention, "system": self.source}

    def peak_strain(self, path) -> np.ndarray:
        strain = np.asarray(path.peak_strain, dtype=float)
        if np.isfinite(self.strain_per_peak):
            return self.strain_per_peak * np.asarray(path.peak_m, dtype=float)
        return strain


def _refuse_beam_options(file: Path, **given: object) -> None:
    bad = [name for name, value in given.items() if value not in (None, False)]
    if bad:
        verb = "needs" if len(bad) == 1 else "need"
        raise PiezobeamError(f"{file}: is a reduced-model file; {', '.join(bad)} {verb} a beam "
                             "(a system file) and cannot be used with it")


def _linear_frequency_hz(model: SteadyModel, mode: int) -> float:
    from ..mhb.backbone import linear_mode

    if not 0 <= mode < model.n:
        raise PiezobeamError(f"--mode: the model has {model.n} coordinate(s); got mode {mode + 1}")
    return linear_mode(model, mode)[0] / (2 * math.pi)


def steady_setup(file: Path | None, *, mode: int, modes: int | None = None, fem: bool = False,
                 elements: int | None = None, point: float | None = None, convention: str | None = None,
                 mode_oscillator: Callable[..., Any] | None = None) -> SteadySetup:
    """The engine's model for FILE (a system file, the paper's set-up, or a reduced-model file).

    ``mode`` is 1-based (the command's --mode).  A reduced-model file refuses the options that
    need a beam; --modes refuses --fem, and --elements needs --fem.
    """
    from ..mhb.models import is_reduced_model_file, read_reduced_model

    k = mode - 1
    if file is not None and is_reduced_model_file(file):
        _refuse_beam_options(file, **{"--modes": modes, "--fem": fem, "--elements": elements,
                                      "--point": point, "--convention": convention})
        ctx = click.get_current_context(silent=True)
        if ctx is not None:
            ctx.meta["piezobeam.system_file"] = str(file)
        model = read_reduced_model(file)
        return SteadySetup(model, "file", f"reduced model {file} (n = {model.n})", k,
                           _linear_frequency_hz(model, k), None, None, str(file))
    if modes is not None and fem:
        raise PiezobeamError("--modes and --fem: choose one model (the N-mode Ritz model or the finite elements)")
    if elements is not None and not fem:
        raise PiezobeamError("--elements: applies to the finite-element model only; add --fem")
    system = resolve_system(file, convention)
    x = system.check_point(system.default_point if point is None else point, "--point")
    source = str(file) if file is not None else "default"
    if fem:
        from ..geometry.fe_models import fe_steady_model

        model = fe_steady_model(system, point=x, elements=elements)  # with the file's beam theory
        desc = f"finite elements ({model.fe_model.mesh.n_elements} elements, {model.n} DOFs)"
        return SteadySetup(model, "fem", desc, k, _linear_frequency_hz(model, k), x, system.convention, source)
    if modes is not None:
        from ..mhb.models import ritz_model
        from ..rom import reduced_model

        model = ritz_model(reduced_model(system, modes=range(modes)), point=x)
        return SteadySetup(model, "ritz", f"Ritz model of modes 1..{modes}", k,
                           _linear_frequency_hz(model, k), x, system.convention, source)
    from ..mhb import oscillator_model

    if mode_oscillator is None:
        from ..hb.mode import mode_oscillator as single_mode

        mode_oscillator = single_mode
    osc = mode_oscillator(system, k, x)
    shape = abs(osc.shape_at_point)
    strain = osc.strain_per_unit_p / shape if shape > 0 else math.nan
    desc = f"single-mode equation (26) of mode {mode}"
    if osc.oscillator.has_nonlinear_damping or osc.oscillator.fe:
        # the polynomial model has no rate terms: the same one mode through the Ritz adapter
        from ..mhb.models import ritz_model
        from ..rom import reduced_model

        model = ritz_model(reduced_model(system, modes=(k,)), point=x)
        return SteadySetup(model, "mode", desc, k, osc.natural_frequency_hz, x, system.convention,
                           source, strain)
    return SteadySetup(oscillator_model(osc), "mode", desc, k,
                       osc.natural_frequency_hz, x, system.convention, source, strain)


def path_json(path, setup: SteadySetup, strain_limit: float | None = None) -> dict:
    """The path's ``to_dict()`` (path, bifurcations, status ...), each point with its peak strain."""
    out = path.to_dict()
    strain = setup.peak_strain(path)
    for p, s in zip(out["path"], strain):
        p["peak_strain"] = float(s) if math.isfinite(s) else None
    out["max_peak_strain"] = float(np.nanmax(strain)) if np.isfinite(strain).any() else None
    if strain_limit is not None:
        out["strain_limit"] = strain_limit
    return out | setup.to_dict()


def require_points(path) -> None:
    """A path without a single point is a failed computation (exit 1)."""
    if path.size == 0:
        raise SolverError(path.message or "no steady state found")


def warn_if_ended_early(path) -> None:
    """A path that did not reach its end: its status and message, on standard error."""
    if not path.success:
        click.echo(f"warning: the path ended early ({path.ending.value}): {path.message}", err=True)


def print_path(path, setup: SteadySetup, strain_limit: float | None = None) -> None:
    """A few lines: the model, the path's extent, its largest state, bifurcations, strain."""
    click.echo(f"{setup.description}, H = {path.harmonics}"
               + (f", x = {setup.point:g} m" if setup.point is not None else "")
               + (f", convention {setup.convention}" if setup.convention else ""))
    unstable = int(np.count_nonzero(~path.stable)) if path.stability_computed else None
    stab = f", {unstable} unstable" if unstable is not None else ""
    click.echo(f"{path.size} points ({path.steps} steps, {path.rejected} rejected{stab}); {path.message}")
    if path.size:
        i = int(np.argmax(path.amplitude_m))
        strain = setup.peak_strain(path)
        click.echo(f"largest harmonic-1 amplitude {path.amplitude_m[i]:.5e} m at {path.frequency_hz[i]:.6g} Hz, "
                   f"{path.voltage_v[i]:.6g} V (peak {path.peak_m[i]:.5e} m, "
                   f"peak strain {number(float(strain[i]), '.3e')})")
        top = float(np.nanmax(strain)) if np.isfinite(strain).any() else math.nan
        if strain_limit is not None and math.isfinite(top) and top > strain_limit:
            click.echo(f"note: peak strain up to {top:.3e}, beyond {strain_limit:g}: the material law is "
                       "extrapolated there")
    for b in path.bifurcations:
        click.echo(f"{b.kind.replace('_', ' '):16s} at {b.frequency_hz:.6g} Hz, {b.voltage_v:.6g} V, "
                   f"amplitude {b.amplitude_m:.5e} m" + ("" if b.located else " (not located)"))


def states_at(path, setup: SteadySetup, voltages) -> list:
    """Every state of a voltage path at each of ``voltages``: one record per voltage.

    Path points exactly at a voltage are taken as they are; where the path crosses it between
    two points, the chord's interpolant is corrected by Newton on the balance at that voltage
    and its stability decided by Hill's method, as on the path.  Branches ascend in amplitude.
    """
    from ..mhb import Balance
    from ..mhb.hill import GROWTH_TOLERANCE
    from ..mhb.output import harmonic_magnitudes, peak_values
    from ..mhb.response import refine_state

    b = Balance(setup.model, path.harmonics)
    omega = 2 * math.pi * float(path.frequency_hz[0])
    U = np.asarray(path.voltage_v, dtype=float)
    X = np.asarray(path.coefficients).reshape(path.size, -1)
    out = []
    for v in voltages:
        found = []   # (x, stable)
        for j in np.flatnonzero(U == v):
            found.append((X[j], bool(path.stable[j]) if path.stability_computed else None))
        for i in np.flatnonzero((U[:-1] - v) * (U[1:] - v) < 0):
            t = (v - U[i]) / (U[i + 1] - U[i])
            got = refine_state(b, (1 - t) * X[i] + t * X[i + 1], omega=omega, voltage=v,
                               stability=path.stability_computed)
            if got is None:
                continue
            x, exps = got
            stable = None if exps is None else not bool(np.any(exps.real > GROWTH_TOLERANCE * omega))
            found.append((x, stable))
        coef = np.array([b.output_coefficients(x) for x, _ in found]).reshape(len(found), b.basis.size)
        mags = harmonic_magnitudes(coef)
        peaks = peak_values(coef)
        strain = _strain_of(setup, b, [x for x, _ in found], peaks)
        order = np.argsort(mags[:, 1], kind="stable") if len(found) else np.zeros(0, dtype=int)
        out.append({"voltage_v": float(v), "frequency_hz": omega / (2 * math.pi),
                    "amplitude_m": [float(mags[k, 1]) for k in order],
                    "harmonics_m": [mags[k].tolist() for k in order],
                    "peak_m": [float(peaks[k]) for k in order],
                    "stable": [found[k][1] for k in order],
                    "peak_strain": [float(strain[k]) for k in order]})
    return out


def _strain_of(setup: SteadySetup, balance: Balance, states: list[np.ndarray], peaks: np.ndarray) -> np.ndarray:
    if np.isfinite(setup.strain_per_peak):
        return setup.strain_per_peak * np.asarray(peaks, dtype=float)
    sampler = getattr(setup.model, "peak_strain", None)
    if sampler is None or not states:
        return np.full(len(states), np.nan)
    return np.array([float(np.max(sampler(balance.samples(x)))) for x in states])
