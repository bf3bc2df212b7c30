"""The report: the paper's study reproduced in one call (``piezobeam report``).

:func:`run_report` runs the study's steps (:func:`builtin_steps`, by name :data:`STEPS`;
both read-only) or the steps it is given, each isolated from the others' failures, and
writes a self-contained ``report.html``, the figures (PNG, SVG), every number behind them
(JSON, CSV), the resolved ``system.toml`` and ``summary.json``.  docs/report.md describes
the output.
"""

from .context import PAPER_FIRST_FREQUENCY, WEAK_FIELD_STRAIN, Context, Settings
from .registry import STEPS, Step, StepOutput, Table, builtin_steps, step, steps_by_name
from .runner import ReportResult, StepRecord, run_report

__all__ = [
    "run_report", "ReportResult", "StepRecord", "STEPS", "Step", "StepOutput", "Table",
    "step", "builtin_steps", "steps_by_name", "Context", "Settings", "PAPER_FIRST_FREQUENCY",
    "WEAK_FIELD_STRAIN",
]
