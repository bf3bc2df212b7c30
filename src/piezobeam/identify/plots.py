"""Figures of a fit: data against the model for every curve, and the residuals."""

from __future__ import annotations

import numpy as np

from ..results import new_axes, new_figure

__all__ = ["plot_fit", "plot_residuals", "plot_validation"]

_MM = 1e3


def plot_validation(v, ax=None):
    """Measured points, the model's branches (stable solid, unstable dashed) and the model at the
    data of a Validation, on ``ax``; returns the Axes.
    """
    ax = new_axes(ax, (6, 4))
    c = v.curve
    x, label = c.abscissa
    amp = np.asarray(v.model_amplitude)
    stable = np.asarray(v.model_stable, bool)
    for b in range(amp.shape[1]):
        a = amp[:, b] * _MM
        ax.plot(v.model_abscissa, np.where(stable[:, b], a, np.nan), "-", color="C0", lw=1.5,
                label="model (stable)" if b == 0 else None)
        if (~stable[:, b] & np.isfinite(a)).any():
            ax.plot(v.model_abscissa, np.where(~stable[:, b], a, np.nan), "--", color="C0", lw=1,
                    label="model (unstable)" if b == 0 else None)
    ax.plot(x, c.amplitude * _MM, "o", color="k", ms=4, mfc="none", label="measured")
    ax.plot(x, v.prediction * _MM, ".", color="C3", ms=4, label="model at data")
    ax.set_xlabel(label)
    ax.set_ylabel(f"amplitude at x = {np.median(c.point) * _MM:.0f} mm (mm)")
    ax.set_title(f"{c.name}, mode {v.mode}{c.curve_kind.fixed(c)}", fontsize="medium")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_fit(result, fig=None):
    """One panel per curve (data and fitted model, :func:`plot_validation`) above the residuals,
    one residual panel per swept quantity (voltage, or frequency for sweeps); the Figure."""
    n = len(result.curves)
    panels = _residual_panels(result)
    if fig is None:
        fig = new_figure((6.4, 3.2 * n + 2.6 * len(panels)))
    grid = fig.add_gridspec(n + len(panels), 1, height_ratios=[3] * n + [2] * len(panels))
    for i, curve in enumerate(result.curves):
        result.validate(curve).plot(fig.add_subplot(grid[i]))
    for j, entries in enumerate(panels.values()):
        _draw_residuals(result, entries, fig.add_subplot(grid[n + j]))
    fig.suptitle(f"fit of {', '.join(result.parameters)} ({result.convention} convention)", fontsize="medium")
    return fig


def plot_residuals(result, ax=None):
    """The residuals of every curve against its swept quantity (the first quantity's curves when
    they differ: :meth:`FitResult.plot_overview` draws them all); the Axes."""
    return _draw_residuals(result, next(iter(_residual_panels(result).values())), new_axes(ax))


def _draw_residuals(result, entries, ax):
    relative = result.residual_kind == "relative"
    for i, x, r in entries:
        ax.plot(x, r * (100 if relative else 1), "-", marker=_MARKERS[i % len(_MARKERS)], ms=4,
                color=f"C{i % 10}", label=result.curves[i].name)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(result.curves[entries[0][0]].abscissa[1])
    ax.set_ylabel("residual (%)" if relative else "residual (rel. to max)")
    ax.legend(fontsize="small", loc="best")
    return ax


_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def _residual_panels(result) -> dict:
    """Axis label -> [(curve index, abscissa, residuals)], in the order the labels first occur."""
    panels: dict = {}
    start = 0
    for i, curve in enumerate(result.curves):
        r = np.asarray(result.residuals[start:start + len(curve)])
        start += len(curve)
        x, label = curve.abscissa
        panels.setdefault(label, []).append((i, x, r))
    return panels
