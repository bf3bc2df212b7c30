"""Figure helpers shared by the steps: Agg figures, the extrapolated-strain band, styles.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas, independent of
pyplot: the report never opens a window and leaves the user's pyplot state alone.
"""

from __future__ import annotations

import numpy as np

from .. import results

__all__ = ["new_figure", "shade_extrapolated", "shade_past_section_peak", "EXTRAPOLATED_COLOR",
           "PAST_PEAK_LABEL"]

EXTRAPOLATED_COLOR = "#f4c7c3"
PAST_PEAK_LABEL = "section law past its maximum (extrapolated)"


def new_figure(nrows: int = 1, ncols: int = 1, width: float = 7.0, height: float = 4.2, **kw):
    """A figure on an Agg canvas and its axes (``squeeze=True`` as in pyplot.subplots)."""
    fig = results.new_figure((width, height))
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


def shade_past_section_peak(ax, x, limit) -> None:
    """Shade the amplitudes above ``limit(x)``: states there put the patched section's
    moment-curvature law past its maximum (which moves with the voltage).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x : array_like, shape (n,)
        Abscissae (the voltage, or any quantity along which the limit is known).
    limit : float or array_like, shape (n,)
        Amplitude (in the y axis' units) at which the peak ceramic strain reaches the section
        law's maximum; inf or NaN where it never does.
    """
    x = np.asarray(x, float)
    lim = np.broadcast_to(np.asarray(limit, float), x.shape)
    lo, hi = ax.get_ylim()
    ok = np.isfinite(lim) & (lim < hi)
    if not ok.any():
        return
    ax.fill_between(x, np.maximum(np.where(ok, lim, hi), lo), hi, where=ok, color=EXTRAPOLATED_COLOR, alpha=0.5,
                    lw=0, zorder=0, label=PAST_PEAK_LABEL)
    ax.set_ylim(lo, hi)
