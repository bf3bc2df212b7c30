"""The report's steps: what a step is, what it returns, and the ordered registry.

A step is a small function ``step(ctx) -> StepOutput``.  It computes one part of the
paper's study from the :class:`~piezobeam.report.context.Context` (the system, the grid
settings and shared caches), draws one figure and says in a sentence what the figure shows.
Steps are independent of each other: each may fail without affecting the others.

New steps are added with the :func:`register` decorator; :data:`STEPS` holds them in the
order they appear in the report.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["Step", "StepOutput", "Table", "STEPS", "register", "registered_steps"]


@dataclass(frozen=True)
class Table:
    """A table of numbers: named columns of equal length.

    Parameters
    ----------
    columns : dict of str to sequence
        Column name (with unit, e.g. ``"U0 (V)"``) to values; shorter columns are padded
        with empty cells when written.
    caption : str
        One line shown above the table in the report.
    fmt : str
        Format of the numbers in the report (``format(value, fmt)``).
    """

    columns: dict[str, Any]
    caption: str = ""
    fmt: str = ".4g"

    @property
    def n_rows(self) -> int:
        return max((len(v) for v in self.columns.values()), default=0)


@dataclass
class StepOutput:
    """What a step produces.

    Parameters
    ----------
    sentence : str
        What the figure shows and how it compares with the paper.  ``{key}`` placeholders
        are replaced by the number ``keys[key]`` (each tagged with ``data-key`` in the HTML).
    keys : dict of str to float
        Key numbers behind the sentence; they also go to ``summary.json``.
    data : dict
        Every number behind the figure (arrays, scalars, nested dicts); written to
        ``data/<step>.json``.
    table : Table
        The main table of numbers; written to ``data/<step>.csv``.
    figure : matplotlib.figure.Figure or None
        Written as ``figures/<step>.png`` and ``.svg`` and embedded in the report.
    show_table : bool
        Whether the table is also printed in the report (it is always written as CSV).
    key_formats : dict of str to str
        Format specs of individual keys (default ``.4g``).
    """

    sentence: str
    keys: dict[str, float] = field(default_factory=dict)
    data: dict = field(default_factory=dict)
    table: Table | None = None
    figure: Any = None
    show_table: bool = False
    key_formats: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Step:
    """One step of the report.

    Parameters
    ----------
    name : str
        Identifier used for file names (``data/<name>.json``) and in ``summary.json``.
    title : str
        Section heading in the report.
    function : callable
        ``function(ctx) -> StepOutput``.
    paper : str
        Where in the paper the step's result is, e.g. ``"Figs. 2-3"``.
    """

    name: str
    title: str
    function: Callable[[Any], StepOutput]
    paper: str = ""

    def __call__(self, ctx) -> StepOutput:
        return self.function(ctx)


STEPS: dict[str, Step] = {}


def register(name: str, title: str, paper: str = ""):
    """Decorator adding ``function(ctx) -> StepOutput`` to :data:`STEPS` as step ``name``.

    Examples
    --------
    >>> @register("example", "An example step")        # doctest: +SKIP
    ... def example(ctx):
    ...     return StepOutput("Nothing to see.")
    """

    def decorate(function):
        STEPS[name] = Step(name, title, function, paper)
        return function

    return decorate


def registered_steps() -> list[Step]:
    """The registered steps in report order (the order of registration)."""
    from . import steps  # noqa: F401  (registers the study's steps)

    return list(STEPS.values())
