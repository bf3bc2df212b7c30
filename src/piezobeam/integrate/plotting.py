"""Figures of time-integration results (matplotlib, no pyplot state)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_steady_state", "plot_steady_state_axes", "plot_sweep", "plot_curve"]

_MM = 1e3


def _figure(fig, size):
    from ..results import new_figure

    return new_figure(size) if fig is None else fig


def _flat(a: np.ndarray, tail: int = 0) -> np.ndarray:
    return a.reshape((-1,) + a.shape[a.ndim - tail:]) if tail else a.reshape(-1)


def plot_steady_state(result, which=-1, fig=None):
    """Waveform (last period) and harmonic spectrum of one run; amplitude curve if several.

    Parameters
    ----------
    result : SteadyStateSimulation
    which : int
        Flat index of the run whose waveform and spectrum are drawn.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    runs = int(np.prod(result.shape))
    panels = 3 if runs > 1 else 2
    fig = _figure(fig, (4.2 * panels, 3.6))
    axes = fig.subplots(1, panels)
    i = int(np.arange(runs)[which])
    _waveform(axes[0], result, i)
    _spectrum(axes[1], result, i)
    if panels == 3:
        _amplitude_curve(axes[2], result, i)
    return fig


def _run_title(result, i) -> str:
    f = _flat(result.frequency_hz)[i]
    u = _flat(result.voltage)[i]
    state = "settled" if _flat(result.settled)[i] else "not settled"
    return f"{f:.5g} Hz, {u:.4g} V ({state})"


def _waveform(ax, result, i) -> None:
    t = _flat(result.time, 1)[i]
    w = _flat(result.displacement_m, 1)[i]
    ax.plot((t - t[0]) * _flat(result.frequency_hz)[i], w * _MM, color="C0")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel("t / T (last period)")
    ax.set_ylabel("w at the point (mm)")
    ax.set_title(_run_title(result, i), fontsize="medium")


def _spectrum(ax, result, i) -> None:
    h = _flat(result.harmonics, 1)[i]
    order = np.arange(h.size)
    finite = h[np.isfinite(h) & (h > 0)]
    scale = finite.max() if finite.size else 1.0
    floor = max(1e-16 * scale, 0.1 * finite.min()) if finite.size else 1e-16
    shown = np.maximum(np.nan_to_num(h, nan=floor), floor) * _MM
    ax.vlines(order, floor * _MM, shown, color="C1")
    ax.plot(order, shown, "o", color="C1", ms=4)
    level = result.tolerance * h[1] * _MM if h.size > 1 and np.isfinite(h[1]) else 0.0
    if level > floor * _MM:
        ax.axhline(level, color="0.5", ls=":", lw=0.8, label="tol x fundamental (residual transient)")
        ax.legend(fontsize="small", loc="upper right")
    ax.set_yscale("log")
    ax.set_ylim(bottom=floor * _MM)
    ax.set_xticks(order)
    ax.set_xlabel("multiple of Omega")
    ax.set_ylabel("harmonic amplitude (mm)")
    ax.set_title("spectrum at the point", fontsize="medium")


def _amplitude_curve(ax, result, i) -> None:
    f = _flat(result.frequency_hz)
    u = _flat(result.voltage)
    x, label = (u, "voltage amplitude (V)") if np.ptp(u) > 0 and np.ptp(f) == 0 else (f, "frequency (Hz)")
    a = _flat(result.amplitude_m) * _MM
    ok = _flat(result.settled)
    order = np.argsort(x, kind="stable")
    ax.plot(x[order], a[order], "-", color="0.6", lw=0.8)
    ax.plot(x[ok], a[ok], ".", color="C0", label="settled")
    if not np.all(ok):
        ax.plot(x[~ok], a[~ok], "x", color="C3", label="not settled / diverged")
    ax.plot(x[i], a[i], "o", mfc="none", color="C1", ms=8)
    ax.set_xlabel(label)
    ax.set_ylabel("fundamental amplitude (mm)")
    ax.legend(fontsize="small")


def plot_sweep(result, ax=None):
    """Fundamental amplitude (mm) against instantaneous frequency (Hz), sweep up and down together.

    The sweep up is solid, the sweep down dashed on top of it; each curve's jump
    (:meth:`SweepCurve.jump`) is marked by a vertical arrow from the amplitude before to
    the amplitude after.

    Parameters
    ----------
    result : FrequencySweep
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = _figure(None, (6.4, 4.2)).subplots()
    # the down sweep dashed and on top, so the up sweep stays visible where they coincide
    for curve, name, style in ((result.up, "sweep up", _UP), (result.down, "sweep down", _DOWN)):
        if curve.frequency_hz.size == 0:
            continue
        color = style["color"]
        ax.plot(curve.frequency_hz, curve.amplitude_m * _MM, color=color, ls=style["ls"], lw=style["lw"],
                zorder=style["zorder"], label=name if curve.success else f"{name} (diverged)")
        step = max(1, curve.frequency_hz.size // 8)
        ax.plot(curve.frequency_hz[step // 2::step], curve.amplitude_m[step // 2::step] * _MM,
                style["marker"], color=color, ms=5, zorder=style["zorder"])
        _jump_arrow(ax, curve, name, color, style["zorder"] + 1)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("fundamental amplitude at the point (mm)")
    ax.set_ylim(bottom=0)
    ax.set_title(f"slow sweep, {result.voltage:.4g} V, {result.rate_hz_per_s:.3g} Hz/s", fontsize="medium")
    ax.legend()
    return ax


def plot_curve(curve, ax=None):
    """One :class:`SweepCurve`: amplitude (mm) against instantaneous frequency, with its jump."""
    if ax is None:
        ax = _figure(None, (6.4, 4.2)).subplots()
    style = _UP if curve.direction == "up" else _DOWN
    name = f"sweep {curve.direction}"
    ax.plot(curve.frequency_hz, curve.amplitude_m * _MM, color=style["color"], ls=style["ls"], lw=style["lw"],
            label=name if curve.success else f"{name} (diverged)")
    _jump_arrow(ax, curve, name, style["color"], style["zorder"] + 1)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("fundamental amplitude at the point (mm)")
    ax.legend()
    return ax


def plot_steady_state_axes(result, ax=None, which=-1):
    """:meth:`SteadyStateSimulation.plot`: the waveform of run ``which`` (one run) or the
    amplitude curve over the runs (several), on one Axes."""
    if ax is None:
        ax = _figure(None, (6.4, 4.2)).subplots()
    runs = int(np.prod(result.shape))
    i = int(np.arange(runs)[which])
    if runs > 1:
        _amplitude_curve(ax, result, i)
    else:
        _waveform(ax, result, i)
    return ax


_UP = {"color": "C0", "ls": "-", "lw": 1.6, "marker": ">", "zorder": 2}
_DOWN = {"color": "C3", "ls": "--", "lw": 1.2, "marker": "<", "zorder": 3}


def _jump_arrow(ax, curve, name, color, zorder) -> None:
    """A vertical arrow at the curve's largest jump (``SweepCurve.jump``), as in the frf plot."""
    jump = curve.jump()
    if jump is None or not all(np.isfinite((jump.frequency_hz, jump.from_m, jump.to_m))):
        return
    f, before, after = jump.frequency_hz, jump.from_m, jump.to_m
    ax.annotate("", xy=(f, after * _MM), xytext=(f, before * _MM), zorder=zorder,
                arrowprops=dict(arrowstyle="->", color=color, lw=1.2, shrinkA=0, shrinkB=0))
    ax.plot([], [], color=color, marker=r"$\uparrow$" if after > before else r"$\downarrow$", ls="none",
            ms=9, label=f"{name}: steepest change at {f:.5g} Hz")
