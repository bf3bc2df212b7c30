"""Ritz reduction of the piezo-beam, section 4.2: the tensors of eq. (25) by quadrature.

With w = sum_k Phi_k p_k (eq. 24) and kappa = sum_j Phi_j'' p_j, the potential
V = int H_L(kappa, U) dx of the section law (piezobeam.system.section) gives the
generalised internal force dV/dp_k = int Phi_k'' M(kappa, U) dx.  Expanding
M = sum_nj m_nj kappa^n U^j term by term:

    K   = int m_10 Phi'' Phi''                 (linear stiffness, composite EI)
    K2  = int m_20 Phi'' Phi'' Phi''           (E_c^(1))
    K3  = int m_30 Phi'' Phi'' Phi'' Phi''     (E_c^(2))
    F   = -int m_01 Phi''                      (gamma_0: forcing per volt)
    G1  = -int m_11 Phi'' Phi''                (gamma_1)
    G2  = -int m_21 Phi'' Phi'' Phi''          (gamma_2)

and the kinetic energy gives M = int rho_A Phi Phi.  Electrostriction (the U^2 term of the
section law) and the non-linear damping moment c_2 kappa^2 kappa' + c_3 kappa'^3
(Section.damping_moment_law) add

    F_E = -int m_02 Phi''                          (U^2 forcing, docs/electrostriction.md)
    C2  = int c_2 Phi'' Phi'' Phi'' Phi''          (p p p' damping, docs/damping.md)
    C3  = int c_3 Phi'' Phi'' Phi'' Phi''          (p' p' p' damping)

Nothing here knows about patches or materials beyond the section law, so any layout is
handled alike.  A beam theory other than the linear one (``[beam] geometry``) adds its terms
from piezobeam.geometry.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry import geometric_terms
from ..modal.solve import MAX_COUNT
from ..system import PiezoBeam, Segment, segments
from ..system.model import require_system
from .model import ReducedModel

__all__ = ["reduced_model", "BASES", "Quadrature"]

BASES = ("piezo", "bare")


@dataclass(frozen=True, eq=False)
class Quadrature:
    """Composite Gauss-Legendre points over the segments.

    Attributes
    ----------
    x, weights : ndarray, shape (q,)
    segment : ndarray of int, shape (q,)
        Index of the segment each point lies in.
    """

    x: np.ndarray
    weights: np.ndarray
    segment: np.ndarray

    @classmethod
    def over(cls, segs: Sequence[Segment], wavenumber: float, points_per_cell: int = 8) -> Quadrature:
        """Points resolving oscillations of up to ``wavenumber`` (rad/m) in every segment.

        Quartic products of shape functions oscillate with four times the shapes'
        wavenumber; each segment is cut into cells of at most a quarter of that
        wavelength and each cell gets ``points_per_cell`` Gauss points (exact for
        polynomials of degree 2 * points_per_cell - 1).
        """
        g, w = np.polynomial.legendre.leggauss(points_per_cell)
        xs, ws, ids = [], [], []
        for i, s in enumerate(segs):
            cells = max(1, int(np.ceil(4.0 * wavenumber * s.length / (2 * np.pi) * 2)))
            edges = np.linspace(s.x0, s.x1, cells + 1)
            half = 0.5 * np.diff(edges)
            mid = 0.5 * (edges[1:] + edges[:-1])
            xs.append((mid[:, None] + half[:, None] * g).ravel())
            ws.append((half[:, None] * w).ravel())
            ids.append(np.full(cells * points_per_cell, i))
        return cls(np.concatenate(xs), np.concatenate(ws), np.concatenate(ids))


def _shape_basis(system: PiezoBeam, basis: str, count: int, modal):
    from ..modal import exact_modes

    if basis not in BASES:
        raise ConfigError("basis", f"unknown basis {basis!r}; expected one of {', '.join(BASES)}")
    if modal is not None:
        return modal
    source = system if basis == "piezo" else system.without_patches()
    return exact_modes(source, count)


def reduced_model(system: PiezoBeam, modes=(0,), basis: str = "piezo", modal=None,
                  quadrature_points: int = 8) -> ReducedModel:
    """The n-mode Ritz model of ``system`` (eq. 25).

    Parameters
    ----------
    system : PiezoBeam
        Its ``convention`` decides how the non-linear parameters are read.
    modes : sequence of int
        0-based indices of the shape functions to use (mode 1 is index 0).
    basis : {'piezo', 'bare'}
        Shape functions: the exact eigenfunctions of the patched beam (default) or those of
        the bare beam (the paper's comparison, section 5).
    modal : ModalResult, optional
        Precomputed modes of the chosen basis (must hold at least max(modes) + 1 modes);
        saves the modal analysis when only material parameters change.
    quadrature_points : int
        Gauss points per quadrature cell (cells of half the quartic products' wavelength).

    Returns
    -------
    ReducedModel

    Raises
    ------
    PiezobeamError
        For a ``system`` that is not a PiezoBeam; ``modes`` that are empty, repeated, not
        integers, or a rigid-body mode (ConfigError naming ``modes``).

    Examples
    --------
    >>> from piezobeam.system import default_system
    >>> rom = reduced_model(default_system(), modes=(0,))
    >>> rom.mass.shape
    (1, 1)
    """
    system = require_system(system)
    idx = _mode_indices(modes)
    modal = _shape_basis(system, basis, int(idx.max()) + 1, modal)
    if len(modal.omega) <= idx.max():
        raise ConfigError("modes", f"the modal result holds {len(modal.omega)} modes, "
                                   f"mode index {idx.max()} requested")
    rigid = idx[idx < modal.n_rigid]
    if rigid.size:
        raise ConfigError("modes", f"mode {rigid[0] + 1} is a rigid-body mode (0 Hz) of this "
                                   f"{system.beam.left}-{system.beam.right} beam, which has "
                                   f"{modal.n_rigid}; its single-mode equation has no stiffness. "
                                   f"Use mode {modal.n_rigid + 1} or higher")
    segs = segments(system)
    wavenumber = _wavenumber(segs, float(np.max(modal.omega[idx])))
    quad = Quadrature.over(segs, wavenumber, quadrature_points)

    def shapes(x, derivative=0):
        x = system.check_point(x, "x")
        return modal.shapes(np.atleast_1d(x), derivative)[idx]

    phi = shapes(quad.x)
    ddphi = shapes(quad.x, 2)
    rho_a = np.array([s.section.rho_A for s in segs])[quad.segment]
    law = np.stack([s.section.moment_law for s in segs])[quad.segment]  # (q, 4, 3)
    w = quad.weights

    def integral(coef, *factors):
        letters = "abcd"[: len(factors)]
        spec = ",".join(f"{l}q" for l in letters)
        return np.einsum(f"q,{spec}->{letters}", w * coef, *factors)

    losses = np.stack([s.section.damping_moment_law for s in segs])[quad.segment]  # (q, 2)
    mass = integral(rho_a, phi, phi)
    geo = geometric_terms(system, lambda x, k: shapes(x, k), quad, segs, quadrature_points)
    stiffness = integral(law[:, 1, 0], ddphi, ddphi) + geo.stiffness
    theory = "" if geo.theory == "linear" else f", {geo.theory} beam"
    return ReducedModel(
        mass=mass,
        damping=system.damping.matrix(mass, stiffness),
        stiffness=stiffness,
        forcing=-integral(law[:, 0, 1], ddphi) + geo.forcing,
        quadratic=integral(law[:, 2, 0], ddphi, ddphi, ddphi) + geo.quadratic,
        cubic=integral(law[:, 3, 0], ddphi, ddphi, ddphi, ddphi) + geo.cubic,
        parametric_linear=-integral(law[:, 1, 1], ddphi, ddphi) + geo.parametric_linear,
        parametric_quadratic=-integral(law[:, 2, 1], ddphi, ddphi, ddphi) + geo.parametric_quadratic,
        shape_values=shapes,
        strain_sampler=_strain_sampler(segs, shapes),
        label=f"{basis} basis, modes {', '.join(str(i + 1) for i in idx)} ({system.convention}{theory})",
        forcing_quadratic=-integral(law[:, 0, 2], ddphi),
        damping_displacement=integral(losses[:, 0], ddphi, ddphi, ddphi, ddphi),
        damping_rate=integral(losses[:, 1], ddphi, ddphi, ddphi, ddphi),
        inertia=geo.inertia if np.any(geo.inertia) else None,
    )


def _mode_indices(modes) -> np.ndarray:
    """The 0-based mode indices as an int array: distinct, non-negative, integers."""
    try:
        items = tuple(modes)
    except TypeError:
        raise ConfigError("modes", f"expected a sequence of 0-based mode indices, got {modes!r}") from None
    bad = [m for m in items if isinstance(m, (bool, np.bool_)) or not isinstance(m, (int, np.integer))]
    if bad:
        raise ConfigError("modes", f"mode indices must be integers (0 = mode 1), got {bad[0]!r}")
    idx = np.asarray(items, dtype=int)
    if idx.size == 0 or idx.min() < 0 or idx.max() >= MAX_COUNT:
        raise ConfigError("modes", f"expected 0-based indices from 0 to {MAX_COUNT - 1}, got {list(items)}")
    if np.unique(idx).size != idx.size:
        raise ConfigError("modes", f"each mode may appear once (a repeated mode makes the mass matrix "
                                   f"singular), got {list(items)}")
    return idx


def _wavenumber(segs: Sequence[Segment], omega: float) -> float:
    """Largest bending wavenumber (omega^2 rhoA / EI)^(1/4) over the segments."""
    return max((omega**2 * s.section.rho_A / s.section.EI) ** 0.25 for s in segs)


def _strain_sampler(segs: Sequence[Segment], shapes, samples: int = 65):
    """Peak |S| in the ceramic: max over active segments of fibre * |sum Phi_k'' p_k|."""
    active = [s for s in segs if s.section.is_active]
    if not active:
        return None
    # Inside each segment only: at a joint, shapes() returns the neighbouring segment's
    # curvature, which jumps with EI.  The end points approach the one-sided limits.
    inner = np.linspace(0.0, 1.0, samples)
    inner[0], inner[-1] = 1e-9, 1.0 - 1e-9
    x = np.concatenate([s.x0 + s.length * inner for s in active])
    fibre = np.repeat([s.section.piezo_fibre for s in active], samples)
    ddphi = shapes(x, 2)  # (n, ns)

    def sample(p):
        return np.max(np.abs(np.asarray(p) @ ddphi) * fibre, axis=-1)

    return sample
