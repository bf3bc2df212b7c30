"""Mode-shape figure: each eigenfunction along the beam, patches shaded."""

from __future__ import annotations

import numpy as np

from ..results import new_axes

__all__ = ["plot_modes"]

PATCH_COLOR = "#e8e0c8"


def plot_modes(result, ax=None, points: int = 601, normalise: bool = True):
    """Draw ``result``'s mode shapes against x (mm); returns the Axes.

    Parameters
    ----------
    result : ModalResult
    ax : matplotlib.axes.Axes, optional
    points : int
    normalise : bool
        Scale each shape to max |Phi| = 1 (otherwise mass-normalised values).
    """
    ax = new_axes(ax, size=(7.0, 4.2))
    x = np.linspace(result.segments.x[0], result.segments.x[-1], points)
    phi = result.shapes(x)
    if normalise:
        phi = phi / np.max(np.abs(phi), axis=1, keepdims=True)
    for x0, x1 in result.patch_regions:
        ax.axvspan(x0 * 1e3, x1 * 1e3, color=PATCH_COLOR, lw=0, zorder=0)
    for k, (row, f) in enumerate(zip(phi, result.frequencies_hz), start=1):
        ax.plot(x * 1e3, row, label=f"mode {k}: {f:.2f} Hz")
    ax.axhline(0.0, color="0.6", lw=0.6, zorder=1)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("Φ_k / max|Φ_k|" if normalise else "Φ_k (kg^-1/2)")
    ax.set_title(f"Exact mode shapes ({result.left}-{result.right}; patches shaded)")
    ax.legend(fontsize=8, loc="best")
    return ax
