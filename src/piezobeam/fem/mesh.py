"""Beam meshes: element boundaries at every segment (patch) edge.

Three ways to choose the elements, all with at least one element per uniform
segment of :func:`piezobeam.system.segments`:

- the paper's mesh (section 6, the default): ``patch_elements`` (3) on each patched
  segment and ``other_elements`` (10) over the remaining length, spread over the
  unpatched segments in proportion to their length;
- ``elements=N``: N elements over all segments in proportion to their length;
- ``size=h``: elements no longer than h in every segment.

Proportional shares are rounded so that the largest element is as short as possible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import PiezobeamError
from ..modal.boundary import BoundaryCondition, boundary
from ..system import PiezoBeam, Segment, segments

__all__ = ["Mesh", "build_mesh", "allocate", "PAPER_PATCH_ELEMENTS", "PAPER_OTHER_ELEMENTS"]

PAPER_PATCH_ELEMENTS = 3
PAPER_OTHER_ELEMENTS = 10


def _fixed_dofs(bc: BoundaryCondition) -> list[int]:
    """Local numbers (0 for w, 1 for w') of the nodal DOFs that ``bc`` prescribes."""
    return [d for d, fixed in enumerate(bc.fixed) if fixed]


@dataclass(frozen=True, eq=False)
class Mesh:
    """Nodes, elements and the segment each element lies in.

    Attributes
    ----------
    nodes : ndarray, shape (n_elements + 1,)
        Node positions, m, increasing from 0 to the beam length.
    segment_of : ndarray of int, shape (n_elements,)
        Index into ``segments`` of each element.
    segments : tuple of Segment
    counts : tuple of int
        Elements per segment.
    left, right : BoundaryCondition
        Supports at x = 0 and x = l (:mod:`piezobeam.modal.boundary`).
    """

    nodes: np.ndarray
    segment_of: np.ndarray
    segments: tuple[Segment, ...]
    counts: tuple[int, ...]
    left: BoundaryCondition
    right: BoundaryCondition

    @property
    def n_elements(self) -> int:
        return len(self.nodes) - 1

    @property
    def lengths(self) -> np.ndarray:
        """Element lengths h_e, m, shape (n_elements,)."""
        return np.diff(self.nodes)

    @property
    def length(self) -> float:
        return float(self.nodes[-1])

    @property
    def n_dofs(self) -> int:
        """DOFs before the boundary conditions: (w, w') at every node."""
        return 2 * len(self.nodes)

    @property
    def element_dofs(self) -> np.ndarray:
        """Global DOF numbers (w1, w1', w2, w2') of every element, shape (n_elements, 4)."""
        first = 2 * np.arange(self.n_elements)
        return first[:, None] + np.arange(4)

    @property
    def free_dofs(self) -> np.ndarray:
        """Global numbers of the DOFs left free by the boundary conditions, ascending."""
        fixed = _fixed_dofs(self.left)
        fixed += [self.n_dofs - 2 + d for d in _fixed_dofs(self.right)]
        return np.setdiff1d(np.arange(self.n_dofs), fixed)

    def locate(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Element index and local coordinate xi of points ``x`` (m) on the beam."""
        x = np.asarray(x, dtype=float)
        e = np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)
        xi = (x - self.nodes[e]) / self.lengths[e]
        return e, xi


def allocate(lengths, total: int) -> list[int]:
    """Split ``total`` elements over segments of ``lengths``, at least one each.

    Shares follow the lengths; each further element goes to the segment whose elements
    are currently longest, which minimises the largest element.

    Examples
    --------
    >>> allocate([0.165, 0.165], 10)
    [5, 5]
    """
    lengths = np.asarray(lengths, dtype=float)
    if total < len(lengths):
        raise PiezobeamError(
            f"{total} elements cannot mesh {len(lengths)} segments (at least one element per segment)")
    counts = np.maximum(1, np.floor(total * lengths / lengths.sum()).astype(int))
    while counts.sum() > total:
        candidates = np.where(counts > 1, lengths / (counts - 1), np.inf)
        counts[np.argmin(candidates)] -= 1
    while counts.sum() < total:
        counts[np.argmax(lengths / counts)] += 1
    return [int(c) for c in counts]


def _patched(segment: Segment) -> bool:
    return len(segment.section.layers) > 1


def _paper_counts(segs, patch_elements: int, other_elements: int) -> list[int]:
    patched = [_patched(s) for s in segs]
    others = [s.length for s, p in zip(segs, patched) if not p]
    spread = iter(allocate(others, max(other_elements, len(others))) if others else [])
    return [patch_elements if p else next(spread) for p in patched]


def build_mesh(system: PiezoBeam, elements: int | None = None, size: float | None = None,
               patch_elements: int = PAPER_PATCH_ELEMENTS,
               other_elements: int = PAPER_OTHER_ELEMENTS, conv=None) -> Mesh:
    """The mesh of ``system``.

    Parameters
    ----------
    system : PiezoBeam
    elements : int, optional
        Total number of elements, spread over all segments in proportion to length.
    size : float, optional
        Largest element length, m.
    patch_elements, other_elements : int
        The paper's mesh (used when neither ``elements`` nor ``size`` is given):
        elements on each patched segment, and over the rest of the beam.
    conv : Convention or str, optional
        Section-law convention; the system's by default.

    Returns
    -------
    Mesh

    Raises
    ------
    PiezobeamError
        Fewer elements than segments, or a non-positive size.

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> build_mesh(default_system()).counts
    (5, 3, 5)
    """
    segs = segments(system, conv)
    if elements is not None and size is not None:
        raise PiezobeamError("give either a number of elements or an element size, not both")
    if elements is not None:
        if isinstance(elements, bool) or int(elements) != elements or elements < 1:
            raise PiezobeamError(f"number of elements must be a positive integer, got {elements!r}")
        counts = allocate([s.length for s in segs], int(elements))
    elif size is not None:
        if not (math.isfinite(size) and size > 0):
            raise PiezobeamError(f"element size must be positive, got {size!r}")
        counts = [max(1, math.ceil(s.length / size * (1 - 1e-12))) for s in segs]
    else:
        if patch_elements < 1 or other_elements < 1:
            raise PiezobeamError("the paper's mesh needs at least one element per segment")
        counts = _paper_counts(segs, patch_elements, other_elements)
    pieces = [np.linspace(s.x0, s.x1, n + 1)[:-1] for s, n in zip(segs, counts)]
    nodes = np.concatenate(pieces + [[segs[-1].x1]])
    segment_of = np.repeat(np.arange(len(segs)), counts)
    return Mesh(nodes, segment_of, segs, tuple(counts), boundary(system.beam.left, "beam.left"),
                boundary(system.beam.right, "beam.right"))
