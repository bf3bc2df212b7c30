"""``--report DIR``: maps over two inputs, histograms, Sobol indices, the best case.

Writes PNG figures, ``summary.json`` (the :class:`~piezobeam.study.analysis.StudyAnalysis`)
and ``summary.md`` (the same as tables) into a directory.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .analysis import analyse

__all__ = ["write_report", "map_pairs", "plot_map", "plot_histogram"]


def _figure():
    from ..results import new_figure

    return new_figure((6.4, 4.6))


def map_pairs(study) -> list:
    """The input pairs to map: ``[report] maps`` (paths), else the first two inputs."""
    by_path = {i.path: i for i in study.inputs}
    raw = study.report.get("maps")
    if raw is None:
        return [tuple(study.inputs[:2])] if len(study.inputs) >= 2 else []
    pairs = []
    for k, pair in enumerate(raw if isinstance(raw, list) else [None]):
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ConfigError(f"report.maps[{k}]", "expected a pair of input paths")
        for p in pair:
            if p not in by_path:
                raise ConfigError(f"report.maps[{k}]", f"{p!r} is not an input; inputs: {', '.join(by_path)}")
        pairs.append((by_path[pair[0]], by_path[pair[1]]))
    return pairs


def _label(ds, name):
    a = ds[name].attrs
    unit = a.get("units", "")
    return f"{a.get('path', name)}" + (f" ({unit})" if unit and unit != "1" else "")


def plot_map(ds, x, y, variable, ax=None):
    """``variable`` over inputs ``x`` and ``y`` (names): an image on a grid, else coloured points.

    Invalid cases are marked with crosses.  Returns the Axes.
    """
    ax = ax if ax is not None else _figure().subplots()
    ok = ds["computed"].values & ~ds["invalid"].values
    xv, yv, z = ds[x].values, ds[y].values, ds[variable].values
    xs, ys = np.unique(xv), np.unique(yv)
    if xs.size * ys.size == xv.size and xs.size > 1 and ys.size > 1:
        grid = np.full((ys.size, xs.size), np.nan)
        grid[np.searchsorted(ys, yv[ok]), np.searchsorted(xs, xv[ok])] = z[ok]
        art = ax.pcolormesh(xs, ys, grid, shading="nearest")
    else:
        art = ax.scatter(xv[ok], yv[ok], c=z[ok], s=14)
    bad = ds["computed"].values & ds["invalid"].values
    if bad.any():
        ax.scatter(xv[bad], yv[bad], marker="x", color="0.4", s=18, label="invalid case")
        ax.legend(loc="best", fontsize="small")
    ax.figure.colorbar(art, ax=ax, label=_label(ds, variable))
    ax.set_xlabel(_label(ds, x))
    ax.set_ylabel(_label(ds, y))
    return ax


def plot_histogram(ds, variable, ax=None):
    """Histogram of ``variable`` over the valid computed cases, with the 5/50/95 % quantiles."""
    ax = ax if ax is not None else _figure().subplots()
    v = ds[variable].values[ds["computed"].values & ~ds["invalid"].values]
    v = v[np.isfinite(v)]
    if v.size:
        ax.hist(v, bins=max(5, min(50, int(math.sqrt(v.size)))), color="C0", alpha=0.8)
        for q, style in zip(np.quantile(v, [0.05, 0.5, 0.95]), (":", "-", ":")):
            ax.axvline(q, color="C3", ls=style, lw=1)
    ax.set_xlabel(_label(ds, variable))
    ax.set_ylabel("cases")
    ax.set_title("5 %, 50 %, 95 % quantiles in red", fontsize="small")
    return ax


def _save(ax, path):
    ax.figure.savefig(path, dpi=120)
    return path.name


def write_report(study, ds, directory) -> dict:
    """Draw the figures and write the summaries into ``directory``; returns the summary dict."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    analysis = analyse(study, ds)
    variables = list(study.variables())
    figures = []
    for xi, yi in map_pairs(study):
        for v in variables:
            figures.append(_save(plot_map(ds, xi.name, yi.name, v), directory / f"map-{xi.name}-{yi.name}-{v}.png"))
    for v in variables:
        figures.append(_save(plot_histogram(ds, v), directory / f"histogram-{v}.png"))
    for v, s in analysis.sobol.items():
        ax = s.plot()
        ax.set_title(v)
        figures.append(_save(ax, directory / f"sobol-{v}.png"))
    summary = {"title": study.title, "study": study.source, **analysis.to_dict(), "figures": figures}
    (directory / "summary.json").write_text(json.dumps(summary, indent=2, default=_plain), encoding="utf-8")
    (directory / "summary.md").write_text(_markdown(study, ds, analysis, figures), encoding="utf-8")
    return summary


def _plain(obj):
    return obj.tolist() if isinstance(obj, np.ndarray) else str(obj)


def _g(x):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.4g}"


def _markdown(study, ds, analysis, figures) -> str:
    lines = [f"# {study.title or 'Study'}", "",
             f"{analysis.computed} of {analysis.cases} cases computed, {analysis.invalid} invalid.", "",
             "## Quantiles of each output (valid cases)", "",
             "| output | unit | count | mean | 5 % | 25 % | 50 % | 75 % | 95 % |",
             "|---|---|---|---|---|---|---|---|---|"]
    for v, q in analysis.quantiles.items():
        cells = [_g(q.get(k)) for k in ("mean", "q5", "q25", "q50", "q75", "q95")]
        lines.append(f"| {v} | {ds[v].attrs.get('units', '')} | {q['count']} | " + " | ".join(cells) + " |")
    lines += ["", "## Sobol indices (95 % confidence half-widths)", ""]
    if analysis.sobol_message:
        lines += [analysis.sobol_message, ""]
    for v, s in analysis.sobol.items():
        lines += [f"**{v}**", "", "| input | S1 | ± | ST | ± |", "|---|---|---|---|---|"]
        for name, i in zip(s.names, range(len(s.names))):
            lines.append(f"| {name} | {s.first[i]:.3f} | {s.first_conf[i]:.3f} | {s.total[i]:.3f} | "
                         f"{s.total_conf[i]:.3f} |")
        lines.append("")
    if analysis.objective is not None:
        o = analysis.objective
        cons = ", ".join(f"{n} {op} {lim:g}" for n, op, lim in o["constraints"]) or "none"
        lines += ["## Best case", "", f"{'largest' if o['maximize'] else 'smallest'} {o['variable']}, "
                  f"subject to: {cons}", ""]
        if analysis.best is None:
            lines.append("No computed case meets the constraints.")
        else:
            b = analysis.best
            lines.append(f"case {b['case']}: " + ", ".join(f"{k} = {v:.6g}" for k, v in b["inputs"].items()))
            lines.append("")
            lines += [f"- {k} = {_g(v)}" for k, v in b["outputs"].items()]
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"
