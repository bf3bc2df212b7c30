"""Evaluating cases: the system file with the case's values, re-validated, then each output.

This is what runs on the workers.  It needs only the :class:`~piezobeam.study.file.Study`
and the cases' input values, and returns plain arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import tomli_w

from ..errors import ConfigError, ParameterError, PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from .outputs import CaseModel
from .paths import with_values

__all__ = ["BatchResult", "case_system", "evaluate_case", "evaluate_batch"]

# Numerical failures of one output of one case: recorded in ``reason``, never fatal.
_FAILURES = (PiezobeamError, ValueError, ArithmeticError, np.linalg.LinAlgError)


@dataclass(frozen=True)
class BatchResult(ResultMixin):
    """The results of consecutive cases.

    Attributes
    ----------
    start : int
        Index of the first case.
    values : dict of str to ndarray, shape (n,)
        Every output variable (NaN where it could not be computed).
    invalid : ndarray of bool, shape (n,)
        True where the case's system is invalid (the loader refused it).
    reason : ndarray of str, shape (n,)
        The loader's message for an invalid case; for a valid case the outputs that failed
        and why; '' when everything was computed.
    seconds : float
        Time spent computing on the worker, s.
    cpu_seconds : float
        CPU time of the worker's process meanwhile, s (below ``seconds`` when the core is shared).
    success : ndarray of bool, shape (n,)
        Per case: valid, and every output computed (``reason`` empty) (property).
    status : piezobeam.results.Status
        SUCCESS when every case succeeded, else NOT_CONVERGED (property; ``reason`` says why
        each other case did not).
    message : str
        How many cases were invalid or had a failed output (property).
    counters : dict
        Empty: the outputs' solvers keep their own counts.
    """

    start: int
    values: dict
    invalid: np.ndarray
    reason: np.ndarray
    seconds: float
    cpu_seconds: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        for name, values in self.values.items():
            self.values[name] = values.view()
            self.values[name].setflags(write=False)

    @property
    def success(self) -> np.ndarray:
        ok = ~np.asarray(self.invalid, bool) & (np.asarray(self.reason) == "")
        ok.setflags(write=False)
        return ok

    @property
    def status(self) -> Status:
        return Status.of(bool(np.all(self.success)), Status.NOT_CONVERGED)

    @property
    def message(self) -> str:
        invalid = int(np.sum(self.invalid))
        failed = int(np.sum(~self.success)) - invalid
        return f"{len(self.invalid)} cases from {self.start}: {invalid} invalid, {failed} with a failed output"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: how the batch ended, its fields, and the per-case ``success``."""
        return json_value({**self._core(), "success_per_case": self.success, "start": self.start,
                           "values": self.values, "invalid": self.invalid, "reason": self.reason,
                           "seconds": self.seconds, "cpu_seconds": self.cpu_seconds})

    def plot(self, ax: Any = None, variable: str | None = None) -> Any:
        """An output ``variable`` (default the first) against the case index, cases where it
        was not computed marked at the bottom; returns the Axes."""
        if not self.values:
            raise ParameterError("variable", "the batch has no output variables")
        name = next(iter(self.values)) if variable is None else variable
        if name not in self.values:
            raise ParameterError("variable", f"{name!r} is not an output of the batch; it has {', '.join(self.values)}")
        ax = new_axes(ax)
        case = self.start + np.arange(len(self.invalid))
        v = np.asarray(self.values[name], float)
        ax.plot(case, v, "o", ms=3, label=name)
        missing = ~np.isfinite(v)
        if missing.any():
            low = np.nanmin(v) if np.isfinite(v).any() else 0.0
            ax.plot(case[missing], np.full(missing.sum(), low), "x", color="0.4", label="not computed")
        ax.set_xlabel("case")
        ax.set_ylabel(name)
        ax.legend(fontsize="small")
        return ax


def case_system(study, values):
    """The case's :class:`~piezobeam.system.PiezoBeam`, or raise the loader's ConfigError.

    Parameters
    ----------
    study : Study
    values : array_like, shape (inputs,)
        SI values in the order of ``study.inputs``.
    """
    from ..system import loads

    doc = with_values(study.base_doc, {i.path: float(v) for i, v in zip(study.inputs, values)})
    return loads(tomli_w.dumps(doc), source="case")


def evaluate_case(study, values) -> tuple:
    """``(outputs, invalid, reason)`` of one case; outputs is ``{store name: float}``."""
    results = {name: math.nan for name in study.variables()}
    try:
        system = case_system(study, values)
    except ConfigError as err:
        return results, True, f"{err.field}: {err.problem}"
    case = CaseModel(system, study.modes_needed)
    failed = []
    for output in study.outputs:
        try:
            computed = output.compute(case)
        except _FAILURES as err:
            failed.append(f"{output.name}: {err}")
            continue
        for suffix, value in computed.items():
            results[f"{output.name}_{suffix}"] = value
    return results, False, "; ".join(failed)


def evaluate_batch(study, start: int, points) -> BatchResult:
    """Evaluate the cases ``points`` (shape (n, inputs)) whose first index is ``start``."""
    import time

    t0, c0 = time.perf_counter(), time.process_time()
    points = np.atleast_2d(np.asarray(points, float))
    names = list(study.variables())
    values = {name: np.full(len(points), np.nan) for name in names}
    invalid = np.zeros(len(points), bool)
    reason = np.full(len(points), "", dtype=object)
    for k, row in enumerate(points):
        out, invalid[k], reason[k] = evaluate_case(study, row)
        for name in names:
            values[name][k] = out[name]
    return BatchResult(start=int(start), values=values, invalid=invalid, reason=reason.astype(str),
                       seconds=time.perf_counter() - t0, cpu_seconds=time.process_time() - c0)


WARM_UPS = [0]  # warm-ups done in this process (the runner's worker plugin does one per worker)


def warm_up(study=None) -> float:
    """Compile and load the numerical kernels in this process (once per worker); returns seconds."""
    import time

    from .file import loads_study

    WARM_UPS[0] += 1
    t0 = time.perf_counter()
    if study is None:
        study = loads_study(_WARM_UP)
    evaluate_batch(study, 0, study.points()[:1])
    return time.perf_counter() - t0


_WARM_UP = """
[[inputs]]
path = "damping.alpha"
values = [0.15]
[[outputs]]
kind = "frf"
voltage = 10
points = 20
[[outputs]]
kind = "response"
voltage = 10
frequency_ratio = 1.0
"""
