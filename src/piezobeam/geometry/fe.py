"""Mid-plane stretching on the finite elements: the second discretisation of :mod:`.stretching`.

The condensed stretching energy (s(w) + nu U)^2 / (2C) of :mod:`.stretching` holds for any
transverse field; with the Hermite interpolation w' = N' q, w'' = B q of the meshed beam
(piezobeam.fem) the slope matrix G = int N'^T N' dx, a = -int z_n B^T dx, C and nu are
integrated element by element (3 Gauss points: exact for the quartic N'^T N'), and

    force_stretch(q, U) = N (G q + a) - (a a^T / C) q,    N = (q.G.q / 2 + a.q + nu U) / C,

with a a^T / C moved into the linear stiffness.  :class:`StretchingTerm` is summed on the FE
steady model (piezobeam.mhb.models.fem_model) of the geometrically linear beam by
:func:`piezobeam.mhb.models.fem_terms.compose`, beside the non-linear material damping of a
lossy system, so that the Ritz and the FE backbones and forced responses of a restrained beam
can be compared.  The Jacobian is dense (the axial force couples every DOF), so this is
meant for meshes of tens of elements.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..mhb.models._arrays import frozen
from ..mhb.models.fem_terms import FETermModel, compose
from ..system.model import PiezoBeam
from .stretching import axial_integrals

__all__ = ["StretchingTerm", "fe_stretching_model"]


@dataclass(frozen=True, eq=False)
class StretchingTerm:
    """Mid-plane stretching in the FE model's own coordinates (a term of
    :mod:`piezobeam.mhb.models.fem_terms`).

    Attributes
    ----------
    slope_matrix : ndarray, shape (n, n)
        G, 1/m (for DOFs in m).
    shift : ndarray, shape (n,)
        a = -int z_n w''-row dx.
    compliance : float
        C = int dx / EA, m/N.
    voltage_stretch : float
        nu = int n_U / EA dx, m/V.
    rates, degree, dense, dissipative
        0, 3, True (the axial force couples every DOF), False.
    stiffness : ndarray, shape (n, n), or None
        a a^T / C, moved into the linear stiffness (None when a = 0).
    """

    slope_matrix: np.ndarray = field(repr=False)
    shift: np.ndarray = field(repr=False)
    compliance: float
    voltage_stretch: float
    rates: int = 0
    degree: int = 3
    dense: bool = True
    dissipative: bool = False
    stiffness: np.ndarray | None = field(init=False, repr=False)

    def __post_init__(self):
        a = self.shift
        object.__setattr__(self, "stiffness", frozen(np.outer(a, a) / self.compliance) if np.any(a) else None)

    def _axial(self, q, u):
        g = q @ self.slope_matrix.T + self.shift              # (N, n): G q + a
        s = 0.5 * np.einsum("Ni,Ni->N", q, g - self.shift) + q @ self.shift
        return g, (s + self.voltage_stretch * np.asarray(u)) / self.compliance

    def force(self, q, u, v=None, a=None) -> np.ndarray:
        """N (G q + a) - (a a^T / C) q, shape (N, n)."""
        q = np.asarray(q)
        g, axial = self._axial(q, u)
        coupling = (q @ self.shift)[:, None] * self.shift / self.compliance
        return axial[:, None] * g - coupling

    def jacobians(self, q, u, v=None, a=None):
        """(d force / d q, shape (N, n, n); None; None)."""
        q = np.asarray(q)
        g, axial = self._axial(q, u)
        dense = (g[:, :, None] * g[:, None, :] - np.outer(self.shift, self.shift)) / self.compliance \
            + axial[:, None, None] * self.slope_matrix
        return dense, None, None

    def force_voltage(self, q, u, v=None, a=None) -> np.ndarray:
        """d force / d u = (nu / C) (G q + a), shape (N, n)."""
        g, _ = self._axial(np.asarray(q), u)
        return self.voltage_stretch / self.compliance * g


def linear_fe_at_gauss_points(system: PiezoBeam, *, geometry: str, point: float, elements: int | None,
                              points: int):
    """What a geometric FE term is built on: the FE model of ``system`` without its beam theory
    (after checking the supports for ``geometry``), its steady model, and the ``points``-point
    Gauss rule of every element.

    Returns
    -------
    fe : FEModel
    base : FEMSteadyModel
    x, weights : ndarray, shape (q,)
        Gauss points (m) and weights (m) over the whole mesh.
    sections : list of Section
        The section at each point.
    """
    from ..fem import FEModel
    from ..fem.hermite import gauss_rule
    from ..mhb.models import fem_model

    replace(system.beam, geometry=geometry)              # validates the supports
    linear = replace(system, beam=replace(system.beam, geometry="linear"))
    fe = FEModel.from_system(linear, elements=elements)
    mesh = fe.mesh
    xi, w = gauss_rule(points)
    x = (mesh.nodes[:-1, None] + mesh.lengths[:, None] * xi[None, :]).ravel()
    weights = (mesh.lengths[:, None] * w[None, :]).ravel()
    sections = [mesh.segments[s].section for s in np.repeat(mesh.segment_of, xi.size)]
    return fe, fem_model(fe, point=point), x, weights, sections


def fe_stretching_model(system: PiezoBeam, *, point: float, elements: int | None = None) -> FETermModel:
    """The FE model of ``system`` with mid-plane stretching (its ``beam.geometry`` is ignored).

    Parameters
    ----------
    system : PiezoBeam
        Supports held axially at both ends (checked as for ``geometry = "stretching"``).
    point : float
        Reporting point x, m.
    elements : int, optional
        Total element count (default: the paper's mesh, :func:`piezobeam.fem.mesh.build_mesh`).

    Returns
    -------
    FETermModel
        The FE steady model with a :class:`StretchingTerm` (after the non-linear material
        damping's term when the system is lossy).

    Raises
    ------
    ConfigError
        Naming ``beam.geometry`` when an end is free.
    """
    fe, base, x, weights, sections = linear_fe_at_gauss_points(system, geometry="stretching", point=point,
                                                              elements=elements, points=3)
    slope = fe.interpolation(x, 1)                       # (q, n)
    curvature = fe.interpolation(x, 2)
    g, a, compliance, nu = axial_integrals(weights, sections, slope.T, curvature.T)
    return compose(base, (StretchingTerm(slope_matrix=frozen(g), shift=frozen(a), compliance=compliance,
                                         voltage_stretch=nu),))
