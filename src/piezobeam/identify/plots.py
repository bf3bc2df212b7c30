"""Figures of a fit: data against the model for every curve, and the residuals."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_fit", "plot_validation"]

_MM = 1e3


def plot_validation(v, ax=None):
    """Measured points, the model's branches (stable solid, unstable dashed), matched points.

    Parameters
    ----------
    v : Validation
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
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
    where = {"amplitude": f" at {np.median(c.frequency_hz):.5g} Hz",
             "sweep": f" at {np.median(c.voltage):.4g} V"}.get(c.kind, "")
    ax.set_title(f"{c.name}, mode {v.mode}{where}", fontsize="medium")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_fit(result, fig=None):
    """One panel per curve (data and fitted model) above a residual panel.

    Parameters
    ----------
    result : FitResult
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(result.curves)
    if fig is None:
        fig = plt.figure(figsize=(6.4, 3.2 * n + 2.6))
    grid = fig.add_gridspec(n + 1, 1, height_ratios=[3] * n + [2])
    for i, curve in enumerate(result.curves):
        ax = fig.add_subplot(grid[i])
        result.validate(curve).plot(ax)
    ax = fig.add_subplot(grid[n])
    start = 0
    for i, curve in enumerate(result.curves):
        r = result.residuals[start:start + len(curve)]
        start += len(curve)
        x, label = curve.abscissa
        ax.plot(x, r * (100 if result.residual_kind == "relative" else 1), "o-", ms=3,
                label=curve.name)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("voltage (V) / frequency (Hz)" if n > 1 else label)
    ax.set_ylabel("residual (%)" if result.residual_kind == "relative" else "residual (rel. to max)")
    ax.legend(fontsize="small", loc="best")
    fig.suptitle(f"fit of {', '.join(result.parameters)} ({result.convention} convention)",
                 fontsize="medium")
    fig.tight_layout()
    return fig
