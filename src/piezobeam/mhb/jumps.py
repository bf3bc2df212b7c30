"""Where a slow frequency sweep lands after each fold of a path: the jump destinations.

A sweep that runs past a fold (turning point) in the direction in which the branch ends has no
nearby steady state left and jumps.  Its destination is found by the dynamics themselves:
the model is integrated in time (:func:`~piezobeam.mhb.simulate`) at a frequency just past the
fold, from the fold's state, in chunks of periods until the harmonic-1 amplitude settles; the
settled last period is then refined by Newton on the balance (:func:`refine_state`) and its
stability decided by Hill's method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import PiezobeamError
from ..results import Jump as _Jump
from .balance import Balance
from .hill import GROWTH_TOLERANCE
from .response import refine_state
from .result import SteadyPath, _frozen, _json
from .simulate import orbit_start, simulate

if TYPE_CHECKING:
    from .model import SteadyModel

__all__ = ["Jump", "jump_destinations"]


@dataclass(frozen=True, eq=False, kw_only=True)
class Jump(_Jump):
    """The jump of a slow sweep at one fold of a frequency path.

    A :class:`piezobeam.results.Jump` (the one type of a jump: ``frequency_hz``, ``from_m``,
    ``to_m``, ``direction``, ``sweep``) with what the time integration found besides.

    Attributes
    ----------
    sweep : str
        ``up`` or ``down``: the sweep direction that runs off the fold.
    frequency_hz, voltage_v : float
        Where (the fold's frequency) and at which voltage.
    from_m, to_m : float
        Harmonic-1 amplitude at the output before (the fold) and after (the destination), m.
    direction : str
        ``up`` or ``down``: the amplitude jumps up or down.
    destination_hz : float
        The frequency just past the fold at which the destination was computed.
    coefficients : ndarray, shape (2H+1, n)
        The destination state.
    stable : bool or None
        Hill's verdict on it (None when refinement failed).
    periods : int
        Periods integrated until the amplitude settled.
    settled : bool
        False when ``max_periods`` ran out first (the destination is then the refined last period).
    """

    voltage_v: float
    destination_hz: float
    coefficients: np.ndarray = field(repr=False)
    stable: bool | None
    periods: int
    settled: bool

    def __post_init__(self) -> None:
        object.__setattr__(self, "coefficients", _frozen(self.coefficients))

    def to_dict(self) -> dict[str, Any]:
        """The keys of :meth:`piezobeam.results.Jump.to_dict` and ``voltage_v``, ``destination_hz``,
        ``stable``, ``settled``, ``periods`` (docs/json.md)."""
        return super().to_dict() | {"voltage_v": _json(self.voltage_v),
                                    "destination_hz": _json(self.destination_hz), "stable": self.stable,
                                    "settled": self.settled, "periods": self.periods}


def _settle(model, frequency_hz, voltage, state, harmonics, chunk, max_periods, tolerance):
    """Integrate chunk by chunk until harmonic 1 changes by less than ``tolerance`` (relative)."""
    samples = 4 * (2 * harmonics + 1)
    previous, periods = math.inf, 0
    while periods < max_periods:
        run = simulate(model, frequency_hz=frequency_hz, voltage=voltage, periods=chunk, initial=state,
                       samples_per_period=samples, harmonics=harmonics, rtol=1e-8, atol=1e-12)
        if not run.success:
            raise PiezobeamError(f"jump at {frequency_hz:.6g} Hz: {run.message}")
        periods += chunk
        state = run.final_state
        amplitude = float(run.harmonics_m[1])
        if abs(amplitude - previous) <= tolerance * max(amplitude, 1e-300):
            return run, periods, True
        previous = amplitude
    return run, periods, False


def jump_destinations(path: SteadyPath, model: SteadyModel, *, offset: float = 1e-4, chunk: int = 40,
                      max_periods: int = 4000, settle_tolerance: float = 1e-3) -> tuple[Jump, ...]:
    """The destination of the slow sweep's jump at every fold of a frequency path.

    Parameters
    ----------
    path : SteadyPath
        A frequency path (``parameter == "frequency"``) with its folds.
    model : SteadyModel
        The model it was computed for (integrated in time: costly for FE models).
    offset : float
        The destination is computed at the fold frequency times (1 +- offset), past the fold.
    chunk, max_periods : int
        Periods per integration chunk, and at most in all.
    settle_tolerance : float
        Relative change of harmonic 1 between chunks below which the motion counts as settled
        (Newton on the balance then lands it on the destination state exactly).

    Returns
    -------
    tuple of Jump
        In the order of the path's folds.
    """
    if path.parameter != "frequency":
        raise PiezobeamError(f"jump_destinations: expected a frequency path, got a {path.parameter} path")
    balance = Balance(model, path.harmonics)
    jumps = []
    for b in path.bifurcations:
        if b.kind != "fold" or not b.located or b.coefficients is None:
            continue
        i = b.index
        side = np.sign(0.5 * (path.frequency_hz[i] + path.frequency_hz[i + 1]) - b.frequency_hz)
        sweep = +1.0 if side < 0 else -1.0          # the branch lies on ``side``: a sweep the other way runs off
        f = b.frequency_hz * (1 + sweep * offset)
        omega = 2 * math.pi * f
        start = orbit_start(b.coefficients, omega=2 * math.pi * b.frequency_hz)
        run, periods, settled = _settle(model, f, b.voltage_v, start, path.harmonics, chunk, max_periods,
                                        settle_tolerance)
        got = refine_state(balance, run.coefficients.ravel(), omega=omega, voltage=b.voltage_v, stability=True)
        if got is None:
            x, stable = run.coefficients.ravel(), None
        else:
            x, exps = got
            stable = not bool(np.any(exps.real > GROWTH_TOLERANCE * omega))
        c = balance.output_coefficients(x)
        to_m = float(math.hypot(c[1], c[2]))
        jumps.append(Jump(sweep="up" if sweep > 0 else "down", frequency_hz=float(b.frequency_hz),
                          voltage_v=float(b.voltage_v), from_m=float(b.amplitude_m), to_m=to_m,
                          direction="up" if to_m > b.amplitude_m else "down", destination_hz=float(f),
                          coefficients=balance.coefficients(x).copy(), stable=stable, periods=periods,
                          settled=settled))
    return tuple(jumps)
