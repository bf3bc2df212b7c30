"""The engine's finite-element model of a system under its own beam theory.

``beam.geometry`` chooses the terms summed on the geometrically linear FE steady model
(:mod:`piezobeam.mhb.models.fem_terms`): none (``"linear"``), mid-plane stretching
(:mod:`.fe`) or the inextensible beam (:mod:`.fe_inextensible`); a lossy system adds the
non-linear material damping beside either.
"""

from __future__ import annotations

from typing import Any

from ..system.model import PiezoBeam

__all__ = ["fe_steady_model"]


def _linear(system: PiezoBeam, *, point: float, elements: int | None = None) -> Any:
    from ..fem import FEModel
    from ..mhb.models import fem_model

    return fem_model(FEModel.from_system(system, elements=elements), point=point)


def _stretching(system: PiezoBeam, *, point: float, elements: int | None = None) -> Any:
    from .fe import fe_stretching_model

    return fe_stretching_model(system, point=point, elements=elements)


def _inextensible(system: PiezoBeam, *, point: float, elements: int | None = None) -> Any:
    from .fe_inextensible import fe_inextensible_model

    return fe_inextensible_model(system, point=point, elements=elements)


# How each beam theory is put on the elements.
BUILDERS = {"linear": _linear, "stretching": _stretching, "inextensible": _inextensible}


def fe_steady_model(system: PiezoBeam, *, point: float, elements: int | None = None) -> Any:
    """The FE steady model of ``system`` with the terms of its beam theory and losses.

    Parameters
    ----------
    system : PiezoBeam
    point : float
        Reporting point x, m.
    elements : int, optional
        Total element count (default: the paper's mesh).

    Returns
    -------
    FEMSteadyModel or FETermModel
        The plain model for a loss-free, geometrically linear system.
    """
    return BUILDERS[system.beam.geometry](system, point=point, elements=elements)
