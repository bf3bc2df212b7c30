"""Writing a step's numbers and figure: JSON, CSV, PNG and SVG.

NaN and infinities become JSON ``null`` and empty CSV cells, so that every file is
standard and readable by any tool.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

__all__ = ["clean", "write_json", "write_csv", "write_figure", "figure_png"]


def clean(obj):
    """``obj`` with arrays as lists, numpy scalars as Python numbers, NaN/inf as None."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def write_json(path: Path, data) -> Path:
    """Write ``data`` (cleaned) as indented JSON."""
    path.write_text(json.dumps(clean(data), indent=2) + "\n", encoding="utf-8")
    return path


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, (float, np.floating)):
        return repr(float(value)) if math.isfinite(value) else ""
    return str(value)


def write_csv(path: Path, columns: dict) -> Path:
    """Write named columns (padded to the longest) as CSV with a header row."""
    names = list(columns)
    values = [list(np.asarray(columns[n], dtype=object).ravel()) for n in names]
    rows = max((len(v) for v in values), default=0)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for i in range(rows):
            writer.writerow([_cell(v[i]) if i < len(v) else "" for v in values])
    return path


def write_figure(figure, stem: Path) -> tuple[Path, Path]:
    """Save ``figure`` as ``stem.png`` and ``stem.svg``; returns both paths."""
    png, svg = stem.with_suffix(".png"), stem.with_suffix(".svg")
    figure.savefig(png, dpi=110)
    figure.savefig(svg)
    return png, svg


def figure_png(figure) -> bytes:
    """The figure as PNG bytes (for embedding in the HTML)."""
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=110)
    return buf.getvalue()
