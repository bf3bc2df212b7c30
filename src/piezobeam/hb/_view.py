"""What the steady-state products share: views of their ``states`` at the point."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..results import ResultMixin, Status
from . import _plot

if TYPE_CHECKING:
    from .steady import SteadyStates


@dataclass(frozen=True, eq=False)
class StatesView(ResultMixin):
    """Base of the products holding ``states`` (SteadyStates, the first field) and, by keyword,
    ``strain_limit`` (peak strain above which the material law is extrapolated) and
    ``amplitude_label`` (the plots' amplitude axis): the result protocol
    (:mod:`piezobeam.results`) taken from the states."""

    states: SteadyStates
    strain_limit: float = field(default=1e-4, kw_only=True)
    amplitude_label: str = field(default="amplitude A", kw_only=True)

    @property
    def success(self) -> bool:
        """False when some point has no bounded single-harmonic steady state."""
        return bool(self.states.success)

    @property
    def status(self) -> Status:
        return self.states.status

    @property
    def message(self) -> str:
        return str(self.states.message)

    @property
    def counters(self) -> dict[str, int]:
        return self.states.counters

    @property
    def amplitude_at_point(self) -> np.ndarray:
        """|Phi(x)| A of every branch at the reporting point, shape (..., 5), m for a
        deflection (the modal amplitude A is ``states.modal_amplitude``)."""
        return self.states.amplitude_at_point

    @property
    def peak_strain(self) -> np.ndarray:
        """Peak ceramic strain of every branch, shape (..., 5)."""
        return self.states.peak_strain

    @property
    def extrapolated(self) -> np.ndarray:
        """True where a steady state's peak strain exceeds ``strain_limit``, shape (..., 5)."""
        with np.errstate(invalid="ignore"):
            return self.peak_strain > self.strain_limit

    def _finish_plot(self, ax, xlabel: str):
        """Labels, the extrapolated region and the legend."""
        ax.set_xlabel(xlabel)
        ax.set_ylabel(self.amplitude_label)
        _plot.shade_extrapolated(ax, _plot.amplitude_limit(
            self.strain_limit, self.states.strain_per_unit_p, self.states.shape_at_point),
            self.strain_limit)
        ax.legend(loc="best", fontsize="small")
        return ax
