"""The result protocol every solver follows, and the one type of a jump.

Like scipy's ``OdeResult`` and diffrax's ``Solution``, every solver returns a frozen
dataclass with the same core:

- ``success`` (bool), ``status`` (:class:`Status`) and ``message`` (str); a batch of runs
  (:class:`~piezobeam.integrate.SteadyStateSimulation`) has ``success`` and ``message`` per
  run, and one ``status`` summing them up;
- ``counters``: the evaluation counts of the solver (dict of int: periods, Newton
  iterations, slow-flow runs ...);
- ``to_dict()``: JSON-ready values (what ``--json`` prints; docs/json.md);
- read-only arrays (:func:`freeze_arrays` in ``__post_init__``);
- ``plot(ax=None)``: draws into ``ax`` (a new pyplot-free figure when omitted) and returns
  the Axes.

:class:`SolverResult` states this as a :class:`typing.Protocol`, so that a new solver (the
multi-harmonic engine, a rod model) can adopt it without inheriting anything;
:class:`ResultMixin` gives the common parts to the dataclasses that want them.
"""

from __future__ import annotations

import enum
import math
import warnings
from dataclasses import dataclass, fields, is_dataclass
from typing import Any, ClassVar, Protocol, cast, runtime_checkable

import numpy as np

__all__ = ["Status", "SolverResult", "ResultMixin", "Jump", "freeze_arrays", "json_value", "new_figure", "new_axes"]


class Status(enum.Enum):
    """How a solver ended (the ``status`` of every result; its value is what JSON shows)."""

    SUCCESS = "success"
    """Solved: every state converged, settled or was verified."""
    NOT_CONVERGED = "not_converged"
    """A budget ran out (periods, Newton iterations) before the convergence test held."""
    NO_SOLUTION = "no_solution"
    """No bounded state exists at some point (e.g. a runaway branch)."""
    DIVERGED = "diverged"
    """The computation left the finite numbers or exceeded its divergence cap."""

    @classmethod
    def of(cls, success: bool, failure: Status) -> Status:
        """SUCCESS when ``success``, else ``failure``."""
        return cls.SUCCESS if success else failure


@runtime_checkable
class SolverResult(Protocol):
    """What every solver's result provides (see the module docstring)."""

    @property
    def success(self) -> bool: ...

    @property
    def status(self) -> Status: ...

    @property
    def message(self) -> str: ...

    @property
    def counters(self) -> dict[str, int]: ...

    def to_dict(self) -> dict[str, Any]: ...

    def plot(self, ax: Any = None) -> Any: ...


def _read_only(value: Any) -> Any:
    """A read-only view of an ndarray; a tuple of them as a tuple of views; else ``value``."""
    if isinstance(value, np.ndarray):
        view = value.view()
        view.setflags(write=False)
        return view
    if type(value) is tuple and any(isinstance(v, np.ndarray) for v in value):
        return tuple(_read_only(v) for v in value)
    return value


def freeze_arrays(obj: Any) -> None:
    """Replace every ndarray field of the dataclass ``obj``, and every ndarray in a tuple field,
    by a read-only view of it.

    A view, so the caller's own array is neither copied nor locked.
    """
    for f in fields(obj):
        value = getattr(obj, f.name)
        frozen = _read_only(value)
        if frozen is not value:
            object.__setattr__(obj, f.name, frozen)


def json_value(value: Any) -> Any:
    """``value`` as plain JSON types: arrays to lists, non-finite floats to None, enums to
    their values, results to their ``to_dict()``."""
    if isinstance(value, enum.Enum):
        return value.value
    if hasattr(value, "to_dict") and callable(value.to_dict):
        return value.to_dict()
    if isinstance(value, np.ndarray):
        return json_value(value.tolist())
    if isinstance(value, (list, tuple)):
        return [json_value(v) for v in value]
    if isinstance(value, dict):
        return {str(k): json_value(v) for k, v in value.items()}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def new_figure(size: tuple[float, float] = (6.4, 4.4)) -> Any:
    """A new figure on an Agg canvas, constrained layout (no pyplot state): the one place the
    library makes a figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_axes(ax: Any = None, size: tuple[float, float] = (6.4, 4.4)) -> Any:
    """``ax``, or the axes of a :func:`new_figure` (no pyplot state)."""
    return ax if ax is not None else new_figure(size).add_subplot()


def renamed_attribute(obj: Any, name: str) -> Any:
    """The value of a renamed amplitude attribute under its old name, with a DeprecationWarning.

    Amplitudes of the modal coordinate carry ``modal_`` in their names (``modal_amplitude``,
    ``peak_modal_amplitude``, ``from_modal_amplitude`` ...) so that they are never mistaken
    for displacements in metres; the old names without it still read, and warn.
    """
    if "amplitude" in name and "modal_amplitude" not in name and not name.startswith("__"):
        new = name.replace("amplitude", "modal_amplitude", 1)
        try:
            value = object.__getattribute__(obj, new)
        except AttributeError:
            pass
        else:
            warnings.warn(f"{type(obj).__name__}.{name} is now {new} (an amplitude of the modal "
                          "coordinate, not metres)", DeprecationWarning, stacklevel=3)
            return value
    raise AttributeError(f"{type(obj).__name__!r} object has no attribute {name!r}")


class ResultMixin:
    """Common parts of the result dataclasses: read-only arrays, counters, ``to_dict()``.

    Subclasses list their counter fields in ``_counters`` and may override
    :meth:`to_dict`; the default gives ``success``, ``status``, ``message``, the counters
    and every other field that is a number, string, bool or array.
    """

    _counters: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        freeze_arrays(self)

    def __getattr__(self, name: str) -> Any:
        return renamed_attribute(self, name)

    @property
    def counters(self) -> dict[str, int]:
        """The solver's evaluation counts, by name."""
        return {name: int(np.sum(getattr(self, name))) for name in self._counters}

    def _core(self) -> dict[str, Any]:
        s: Any = self
        return {"success": bool(np.all(s.success)), "status": s.status.value, "message": str(s.message)}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready values of the result (arrays as lists, NaN as None)."""
        out = self._core()
        out.update(self.counters)
        names: list[str] = [f.name for f in fields(cast(Any, self))] if is_dataclass(self) else []
        for name in names:
            value = getattr(self, name)
            if name in out or not isinstance(value, (int, float, str, bool, np.ndarray, np.number)):
                continue
            out[name] = value
        return json_value(out)


@dataclass(frozen=True)
class Jump:
    """A jump of the steady amplitude where a slow sweep leaves a branch: the one type used by
    the harmonic balance (:func:`piezobeam.hb.frequency_response`, :class:`piezobeam.hb.SweepPath`)
    and the time-integrated sweeps (:meth:`piezobeam.integrate.SweepCurve.jump`).

    Attributes
    ----------
    frequency_hz : float
        Where the jump starts (the fold, or the last calm cycle of a sweep), Hz.
    from_m, to_m : float
        Amplitude at the output point before and after the jump, m (|Phi(x)| A; for a bare
        oscillator, Phi = 1, the modal amplitude).
    direction : {'up', 'down'}
        Whether the amplitude jumps up or down.
    sweep : {'up', 'down'}
        The frequency sweep direction that reaches it.
    from_modal_amplitude, to_modal_amplitude : float
        The same as amplitudes A of the modal coordinate (NaN where not known, as for the
        time-integrated sweeps).
    from_phase, to_phase : float
        Phase lag phi (rad) of the states before and after (NaN where not known).
    to_frequency_hz : float
        Where the state has settled on its new branch (NaN where the jump is instantaneous,
        as at a fold of the balance).
    """

    frequency_hz: float
    from_m: float
    to_m: float
    direction: str
    sweep: str
    from_modal_amplitude: float = float("nan")
    to_modal_amplitude: float = float("nan")
    from_phase: float = float("nan")
    to_phase: float = float("nan")
    to_frequency_hz: float = float("nan")

    def __getattr__(self, name: str) -> Any:
        return renamed_attribute(self, name)

    @property
    def omega(self) -> float:
        """2 pi ``frequency_hz``, rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    def at_point(self, shape_at_point: float) -> Jump:
        """The same jump with ``from_m`` and ``to_m`` = |Phi(x)| times the modal amplitudes."""
        s = abs(float(shape_at_point))
        return Jump(self.frequency_hz, s * self.from_modal_amplitude, s * self.to_modal_amplitude,
                    self.direction, self.sweep, self.from_modal_amplitude, self.to_modal_amplitude,
                    self.from_phase, self.to_phase, self.to_frequency_hz)

    def to_dict(self) -> dict[str, Any]:
        """``{"frequency_hz", "from_m", "to_m", "direction", "sweep"}`` (docs/json.md)."""
        return json_value({"frequency_hz": self.frequency_hz, "from_m": self.from_m, "to_m": self.to_m,
                           "direction": self.direction, "sweep": self.sweep})
