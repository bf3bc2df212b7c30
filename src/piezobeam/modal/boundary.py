"""End supports of the beam as objects: which nodal DOFs they fix, which end values they free.

Each support fixes some of the two nodal displacements (w, w') and leaves the other two
of the four end quantities (w, w', w'', w''') free.  A new support is a new
:class:`BoundaryCondition`, not a new branch in the solver.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["BoundaryCondition", "BOUNDARY", "boundary", "rigid_motions"]


@dataclass(frozen=True)
class BoundaryCondition:
    """An end support.

    Attributes
    ----------
    name : str
    fixes_w, fixes_slope : bool
        Whether the deflection w and the slope w' are prescribed (zero) at the end.
    nonzero : tuple of int
        The two derivative orders of Phi that the support leaves unprescribed, in the
        order used by the sign rule (the first is made positive at the right end).
    """

    name: str
    fixes_w: bool
    fixes_slope: bool
    nonzero: tuple[int, int]

    @property
    def fixed(self) -> tuple[bool, bool]:
        """(w fixed, w' fixed)."""
        return self.fixes_w, self.fixes_slope


BOUNDARY = {
    bc.name: bc
    for bc in (
        BoundaryCondition("clamped", True, True, (2, 3)),
        BoundaryCondition("free", False, False, (0, 1)),
        BoundaryCondition("pinned", True, False, (1, 3)),
        BoundaryCondition("sliding", False, True, (0, 2)),
    )
}


def boundary(name: str | BoundaryCondition, field: str = "boundary") -> BoundaryCondition:
    """The support called ``name`` (``clamped``, ``free``, ``pinned`` or ``sliding``)."""
    if isinstance(name, BoundaryCondition):
        return name
    try:
        return BOUNDARY[name]
    except (KeyError, TypeError):
        raise ConfigError(field, f"unknown boundary condition {name!r}; expected one of "
                                 f"{', '.join(BOUNDARY)}") from None


def rigid_motions(left: BoundaryCondition, right: BoundaryCondition) -> tuple[bool, str | None]:
    """Which rigid-body motions w = a + b x the supports admit.

    Returns
    -------
    translation : bool
        True when no end fixes w.
    rotation : {None, 'centre', 'left', 'right'}
        The rotation axis: ``'centre'`` (centre of mass) when no end fixes anything,
        ``'left'``/``'right'`` when that end is pinned and the other free; None when no
        rotation is admitted.
    """
    translation = not (left.fixes_w or right.fixes_w)
    if left.fixes_slope or right.fixes_slope or (left.fixes_w and right.fixes_w):
        return translation, None
    if left.fixes_w:
        return translation, "left"
    if right.fixes_w:
        return translation, "right"
    return translation, "centre"
