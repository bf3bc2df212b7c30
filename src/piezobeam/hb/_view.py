"""What the steady-state products share: views of their ``states`` at the point."""

from __future__ import annotations

import numpy as np

from . import _plot


class StatesView:
    """Mixin for products holding ``states`` (SteadyStates) and ``strain_limit``."""

    @property
    def amplitude(self) -> np.ndarray:
        """|Phi(x)| A of every branch, shape (..., 5)."""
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
