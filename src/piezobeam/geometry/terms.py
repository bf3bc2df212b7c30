"""The geometric additions to the Ritz tensors, for the theory a system's beam names."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..system.model import GEOMETRIES, PiezoBeam
from .inextensible import cumulative_products, inextensible_terms
from .stretching import stretching_terms

__all__ = ["GeometricTerms", "geometric_terms", "material_linear", "with_geometry"]


@dataclass(frozen=True, eq=False)
class GeometricTerms:
    """What a beam theory adds to the n-mode model of eq. (25).

    Attributes
    ----------
    theory : str
        One of ``linear``, ``stretching``, ``inextensible``.
    stiffness : ndarray, shape (n, n)
    forcing : ndarray, shape (n,)
    quadratic : ndarray, shape (n, n, n)
    cubic : ndarray, shape (n, n, n, n)
    parametric_linear : ndarray, shape (n, n)
    parametric_quadratic : ndarray, shape (n, n, n)
        Additions to the tensors of the same names of :class:`piezobeam.rom.ReducedModel`.
    inertia : ndarray, shape (n, n, n, n)
        N of the longitudinal inertia force N[m, i, k, l] p_i (p_k p_l'' + p_k' p_l'), kg/m^2
        (zero unless ``inextensible``).
    """

    theory: str
    stiffness: np.ndarray
    forcing: np.ndarray
    quadratic: np.ndarray
    cubic: np.ndarray
    parametric_linear: np.ndarray
    parametric_quadratic: np.ndarray
    inertia: np.ndarray

    @classmethod
    def zero(cls, theory: str, n: int) -> GeometricTerms:
        return cls(theory, np.zeros((n, n)), np.zeros(n), np.zeros((n,) * 3), np.zeros((n,) * 4),
                   np.zeros((n, n)), np.zeros((n,) * 3), np.zeros((n,) * 4))


def geometric_terms(system: PiezoBeam, shapes, quad, segs, points_per_cell: int) -> GeometricTerms:
    """The additions of ``system.beam.geometry`` to the Ritz tensors.

    Parameters
    ----------
    system : PiezoBeam
    shapes : callable
        ``shapes(x, derivative) -> ndarray, shape (n, len(x))``: the Ritz shape functions.
    quad : piezobeam.rom.Quadrature
        The quadrature of the material tensors (Gauss cells inside the segments).
    segs : sequence of Segment
        ``piezobeam.system.segments(system)``.
    points_per_cell : int
        Gauss points per cell of ``quad`` (the nested rule of the longitudinal inertia uses as many).

    Returns
    -------
    GeometricTerms
        All zero for ``geometry = "linear"``.
    """
    theory = system.beam.geometry
    if theory == "linear":
        return GeometricTerms.zero(theory, shapes(quad.x[:1], 0).shape[0])
    dphi, ddphi = shapes(quad.x, 1), shapes(quad.x, 2)
    out = GeometricTerms.zero(theory, dphi.shape[0])
    if theory == "stretching":
        return replace(out, **stretching_terms(quad, segs, dphi, ddphi))
    if theory == "inextensible":
        psi = cumulative_products(quad, lambda x: shapes(x, 1), points_per_cell,
                                  from_right=system.beam.left == "free")
        return replace(out, **inextensible_terms(quad, segs, dphi, ddphi, psi))
    return out


def material_linear(system: PiezoBeam) -> PiezoBeam:
    """``system`` with the material law linear (E_c^(1) = E_c^(2) = d31^(1) = d31^(2) = 0, no
    electrostriction, no non-linear damping): geometry alone."""
    return system.with_materials(*(replace(m, youngs_modulus_1=0.0, youngs_modulus_2=0.0, d31_1=0.0, d31_2=0.0,
                                           electrostriction_31=0.0, strain_damping_2=0.0, rate_damping_3=0.0)
                                   for m in system.materials))


def with_geometry(system: PiezoBeam, geometry: str) -> PiezoBeam:
    """``system`` under the beam theory ``geometry`` (one of GEOMETRIES; checked against its supports)."""
    if geometry not in GEOMETRIES:
        from ..errors import ConfigError
        raise ConfigError("geometry", f"unknown beam theory {geometry!r}; expected one of {', '.join(GEOMETRIES)}")
    return replace(system, beam=replace(system.beam, geometry=geometry))
