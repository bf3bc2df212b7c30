"""The report: the paper's study reproduced in one call (``piezobeam report``).

:func:`run_report` runs every registered step (:data:`STEPS`), each isolated from the
others' failures, and writes a self-contained ``report.html``, the figures (PNG, SVG),
every number behind them (JSON, CSV), the resolved ``system.toml`` and ``summary.json``.
docs/report.md describes the output.
"""

from .context import PAPER_FIRST_FREQUENCY, WEAK_FIELD_STRAIN, Context, Settings
from .registry import STEPS, Step, StepOutput, Table, register, registered_steps
from .runner import ReportResult, StepRecord, run_report

__all__ = [
    "run_report", "ReportResult", "StepRecord", "STEPS", "Step", "StepOutput", "Table",
    "register", "registered_steps", "Context", "Settings", "PAPER_FIRST_FREQUENCY",
    "WEAK_FIELD_STRAIN",
]
