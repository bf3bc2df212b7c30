"""Exact linear modes of the segmented piezo-beam (section 4.1, eqs. 20-23).

The beam is cut at every patch edge into uniform Euler-Bernoulli segments; the exact
dynamic stiffness of each, assembled over the joints, gives the natural frequencies by
the Wittrick-Williams algorithm and the eigenfunctions from its null vectors.
"""

from .boundary import BOUNDARY, BoundaryCondition
from .result import ModalResult, SegmentData
from .solve import exact_modes, exact_modes_of_segments, mode_count_below

__all__ = ["exact_modes", "exact_modes_of_segments", "mode_count_below", "ModalResult",
           "SegmentData", "BoundaryCondition", "BOUNDARY"]
