"""Figure helpers shared by the steps: Agg figures, the extrapolated-strain band, styles.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas, independent of
pyplot: the report never opens a window and leaves the user's pyplot state alone.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["new_figure", "shade_extrapolated", "EXTRAPOLATED_COLOR"]

EXTRAPOLATED_COLOR = "#f4c7c3"


def new_figure(nrows: int = 1, ncols: int = 1, width: float = 7.0, height: float = 4.2, **kw):
    """A figure on an Agg canvas and its axes (``squeeze=True`` as in pyplot.subplots)."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, **kw)
    return fig, axes


def shade_extrapolated(ax, limit: float, strain_limit: float, axis: str = "y") -> None:
    """Shade the part of ``ax`` beyond the amplitude at which the ceramic strain reaches the limit.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    limit : float
        Amplitude (in the axis' units) at which the peak ceramic strain equals
        ``strain_limit``; NaN or inf draws nothing.
    strain_limit : float
        The weak-field strain, for the legend label.
    axis : {'y', 'x'}
        Which axis carries the amplitude.
    """
    if not np.isfinite(limit):
        return
    lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
    if limit >= hi:
        return
    label = f"extrapolated: ceramic strain > {strain_limit:.0e}"
    if axis == "y":
        ax.axhspan(max(limit, lo), hi, color=EXTRAPOLATED_COLOR, alpha=0.5, lw=0, zorder=0, label=label)
        ax.set_ylim(lo, hi)
    else:
        ax.axvspan(max(limit, lo), hi, color=EXTRAPOLATED_COLOR, alpha=0.5, lw=0, zorder=0, label=label)
        ax.set_xlim(lo, hi)
