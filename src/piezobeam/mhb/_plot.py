"""Drawing of a :class:`~piezobeam.mhb.result.SteadyPath` (no pyplot state)."""

from __future__ import annotations

import numpy as np

from ..results import new_axes

_MARKERS = {"fold": "o", "branch_point": "s", "period_doubling": "D", "neimark_sacker": "^"}


def _runs(flags):
    """(first, last) point indices of runs of constant value; each run ends where the next starts."""
    starts = np.concatenate([[0], np.flatnonzero(np.diff(flags.astype(int))) + 1])
    ends = np.append(starts[1:], flags.size - 1)
    return list(zip(starts, ends))


def plot_path(path, ax=None, label=None):
    ax = new_axes(ax)
    x = path.voltage_v if path.parameter == "voltage" else path.frequency_hz
    y = path.amplitude_m
    stable = path.stable if path.stability_computed else np.ones(path.size, bool)
    line = None
    for a, b in _runs(stable):
        style = "-" if stable[a] else "--"
        kw = {"color": line.get_color()} if line is not None else {}
        (line,) = ax.plot(x[a:b + 1], y[a:b + 1], style, label=label if line is None else None, **kw)
    for kind in _MARKERS:
        pts = [bif for bif in path.bifurcations if bif.kind == kind]
        if pts:
            bx = [p.voltage_v if path.parameter == "voltage" else p.frequency_hz for p in pts]
            ax.plot(bx, [p.amplitude_m for p in pts], _MARKERS[kind], mfc="none", color="k",
                    label=kind.replace("_", " "))
    ax.set_xlabel("voltage amplitude (V)" if path.parameter == "voltage" else "frequency (Hz)")
    ax.set_ylabel("amplitude of harmonic 1 (m)")
    if path.bifurcations or label:
        ax.legend()
    return ax
