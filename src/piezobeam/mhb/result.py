"""Results of the steady-state engine: a path of periodic states and its bifurcations.

:class:`SteadyPath` follows the result protocol of :mod:`piezobeam.results`: ``success``,
``status`` (:class:`piezobeam.results.Status`), ``message``, ``counters``, ``to_dict()``,
read-only arrays and ``plot(ax=None)``; how the continuation ended in detail is ``ending``
(:class:`~piezobeam.mhb.continuation.Ending`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..results import ResultMixin, Status
from .continuation import Ending

__all__ = ["Bifurcation", "SteadyPath", "Ending"]


def _frozen(arr) -> np.ndarray:
    arr = np.array(arr)
    arr.setflags(write=False)
    return arr


def _json(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class Bifurcation:
    """A located bifurcation of a path.

    Attributes
    ----------
    kind : str
        ``fold``, ``branch_point``, ``period_doubling`` or ``neimark_sacker``.
    frequency_hz, voltage_v : float
        Where it is.
    amplitude_m : float
        Magnitude of harmonic 1 at the output there.
    index : int
        It lies between path points ``index`` and ``index + 1``.
    located : bool
        False when the refinement did not converge (then the chord midpoint is reported).
    coefficients : ndarray, shape (2H+1, n)
        The state there (harmonic coefficients of q), e.g. to start another path from it.
    """

    kind: str
    frequency_hz: float
    voltage_v: float
    amplitude_m: float
    index: int
    located: bool = True
    coefficients: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.coefficients is not None:
            object.__setattr__(self, "coefficients", _frozen(self.coefficients))

    def to_dict(self) -> dict[str, Any]:
        """``{"kind", "frequency_hz", "voltage_v", "amplitude_m"}`` (docs/json.md)."""
        return {"kind": self.kind, "frequency_hz": _json(self.frequency_hz), "voltage_v": _json(self.voltage_v),
                "amplitude_m": _json(self.amplitude_m)}


@dataclass(frozen=True, eq=False)
class SteadyPath(ResultMixin):
    """A continued path of periodic steady states, in continuation order.

    Attributes
    ----------
    parameter : str
        What was continued: ``frequency``, ``voltage`` or ``amplitude`` (a backbone).
    harmonics : int
        H.
    frequency_hz, voltage_v : ndarray, shape (P,)
        Excitation (or, on a backbone, free-vibration) frequency and voltage amplitude.
    coefficients : ndarray, shape (P, 2H+1, n)
        Harmonic coefficients of q (rows: constant, cos 1, sin 1, ..., cos H, sin H).
    output_coefficients : ndarray, shape (P, 2H+1)
        The same of the output displacement (m).
    harmonics_m : ndarray, shape (P, H+1)
        Magnitudes of harmonics 0..H at the output, m.
    amplitude_m : ndarray, shape (P,)
        harmonics_m[:, 1].
    peak_m : ndarray, shape (P,)
        max |output(t)| over a period, m.
    peak_strain : ndarray, shape (P,)
        From the model's optional ``peak_strain``; NaN when the model has none.
    stable : ndarray of bool, shape (P,)
        Hill stability (meaningful only when ``stability_computed``).
    exponents : ndarray of complex, shape (P, 2n)
        Floquet exponents, rad/s (NaN when not computed).
    harmonic_share : ndarray, shape (P,)
        RMS share of harmonic H in q (mass-weighted).
    share_tolerance : float
    bifurcations : tuple of Bifurcation
    success : bool
        The path ended where it should (``ending`` is ``completed``, ``left_range`` or ``stopped``).
    ending : Ending
        How the continuation ended: ``completed``, ``left_range``, ``stopped``, ``max_steps``,
        ``step_too_small`` or ``start_failed``.
    message : str
    nfev, njev, steps, rejected : int
        Residual and Jacobian evaluations, accepted and rejected steps (also as ``counters``).
    status : piezobeam.results.Status
        ``ending`` in the project's terms (property): SUCCESS, or NOT_CONVERGED when a budget
        ran out or the corrector failed.
    """

    parameter: str
    harmonics: int
    frequency_hz: np.ndarray
    voltage_v: np.ndarray
    coefficients: np.ndarray
    output_coefficients: np.ndarray
    harmonics_m: np.ndarray
    amplitude_m: np.ndarray
    peak_m: np.ndarray
    peak_strain: np.ndarray
    stable: np.ndarray
    exponents: np.ndarray
    harmonic_share: np.ndarray
    share_tolerance: float
    stability_computed: bool
    bifurcations: tuple[Bifurcation, ...]
    success: bool
    ending: Ending
    message: str
    nfev: int
    njev: int
    steps: int
    rejected: int

    _counters: ClassVar[tuple[str, ...]] = ("nfev", "njev", "steps", "rejected")

    @property
    def status(self) -> Status:
        """How the path ended, in the terms of :class:`piezobeam.results.Status`."""
        return self.ending.status

    @property
    def size(self) -> int:
        return self.frequency_hz.size

    @property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers exp(lambda T), shape (P, 2n)."""
        omega = 2 * np.pi * self.frequency_hz[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.exp(self.exponents * 2 * np.pi / omega)

    @property
    def highest_share(self) -> float:
        """The largest share of harmonic H on the path."""
        return float(self.harmonic_share.max(initial=0.0))

    @property
    def harmonics_converged(self) -> bool | None:
        """True when harmonic H's share stays within ``share_tolerance`` (None for H = 1: undecidable)."""
        if self.harmonics < 2:
            return None
        return bool(self.highest_share <= self.share_tolerance)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``path`` (continuation order) and ``bifurcations``, plus how the path ended.

        The key ``status`` keeps the value it has always had in ``--json``, the continuation's
        ``ending``; the protocol's :class:`~piezobeam.results.Status` is ``result_status``
        (docs/json.md)."""
        path = [{"frequency_hz": _json(f), "voltage_v": _json(u), "amplitude_m": _json(a),
                 "harmonics_m": [_json(h) for h in hm], "peak_m": _json(p),
                 "stable": bool(s) if self.stability_computed else None}
                for f, u, a, hm, p, s in zip(self.frequency_hz, self.voltage_v, self.amplitude_m,
                                             self.harmonics_m, self.peak_m, self.stable)]
        return {"path": path, "bifurcations": [b.to_dict() for b in self.bifurcations],
                "parameter": self.parameter, "harmonics": self.harmonics, "success": self.success,
                "status": self.ending.value, "ending": self.ending.value, "result_status": self.status.value,
                "message": self.message,
                "highest_harmonic_share": _json(self.highest_share), "harmonics_converged": self.harmonics_converged,
                "nfev": self.nfev, "njev": self.njev, "steps": self.steps, "rejected": self.rejected}

    def plot(self, ax: Any = None, *, label: str | None = None) -> Any:
        """Amplitude of harmonic 1 against frequency (or voltage): stable solid, unstable dashed.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from ._plot import plot_path
        return plot_path(self, ax, label)
