"""The inextensible beam (one end held axially, the other free): the modal tensors.

Derivation (docs/geometry.md; the planar case of Crespo da Silva & Glynn 1978).  The beam's
axis does not stretch, (1 + u')^2 + w'^2 = 1, so to third order

    u' = -w'^2 / 2,    u(x) = -1/2 int_{x_a}^{x} w'^2 ds,

x_a being the end that holds the beam axially (the other end is free).  The rotation theta
of the section has sin(theta) = w', and the curvature is theta' = w'' / sqrt(1 - w'^2)
= w'' (1 + w'^2 / 2) + O(w^5).  The section law of the project acts on that curvature, so to
the same order (degree three in w and U jointly):

- bending energy EI/2 kappa^2 = EI/2 (w''^2 + w''^2 w'^2): the stiffness terms
  V = 1/2 int EI w''^2 w'^2 dx;
- the voltage's bending moment m_01 U kappa gains m_01 U w'' w'^2 / 2 (a parametric term);
- the material's own non-linear terms gain only O(w^5) and are kept as they are;
- kinetic energy rho_A/2 (w_t^2 + u_t^2) with u_t = -int_{x_a}^x w' w_t' ds: the
  longitudinal inertia T_u = 1/2 int rho_A (int_{x_a}^x w' w_t' ds)^2 dx.

With w = sum Phi_k p_k and Psi_ij(x) = int_{x_a}^x Phi_i' Phi_j' ds the Ritz tensors are

    K3[m, a, b, c] = sym_abc int EI (Phi_m'' Phi_a'' Phi_b' Phi_c' + Phi_a'' Phi_b'' Phi_m' Phi_c')
    G2[k, i, j]    = -1/2 int m_01 (Phi_k'' Phi_i' Phi_j' + Phi_i'' Phi_j' Phi_k' + Phi_j'' Phi_i' Phi_k')
    N[m, i, k, l]  = int rho_A Psi_mi Psi_kl dx,

and Lagrange's equations of T_u = 1/2 N[i, j, k, l] p_i p_j' p_k p_l' give the inertia force

    d/dt dT_u/dp_m' - dT_u/dp_m = N[m, i, k, l] p_i (p_k p_l'' + p_k' p_l'),

the q^2 q'' and q q'^2 terms (the two velocity terms of d/dt and of dT/dp cancel in pairs
by the symmetries N[i,j,k,l] = N[j,i,k,l] = N[k,l,i,j]).  The force is conservative.  For
one uniform cantilever mode (mass-normalised, unit length and stiffness) K3 and N are the
coefficients 40.44 and 4.597 of the literature (docs/geometry.md); the first mode hardens.
"""

from __future__ import annotations

import numpy as np

__all__ = ["inextensible_terms", "cumulative_products"]


def _symmetrise_last3(t: np.ndarray) -> np.ndarray:
    perms = ((1, 2, 3), (1, 3, 2), (2, 1, 3), (2, 3, 1), (3, 1, 2), (3, 2, 1))
    out = np.zeros_like(t)
    for p in perms:
        out += t.transpose((0, *p))
    return out / 6.0


def cumulative_products(quad, derivative, gauss_points: int, from_right: bool) -> np.ndarray:
    """Psi_ij(x_q) = int_{x_a}^{x_q} Phi_i' Phi_j' ds at every quadrature point, shape (n, n, q).

    ``derivative(x)`` returns Phi' at points x, shape (n, len(x)).  Each quadrature point lies
    in a Gauss cell; the integral is the sum over the cells before it plus a nested Gauss
    rule from the cell's start to the point (exact to the rule's degree like the outer one).
    ``from_right`` measures from x = l (the held end on the right).
    """
    x, w = quad.x, quad.weights
    g, gw = np.polynomial.legendre.leggauss(gauss_points)
    cell = np.arange(x.size) // gauss_points
    starts = np.empty(cell.max() + 1)
    # A cell's start: its midpoint minus half its width (the weights of a cell sum to its width).
    width = np.bincount(cell, weights=w)
    mid = np.bincount(cell, weights=x) / gauss_points
    starts[:] = mid - 0.5 * width
    d = derivative(x)
    per_cell = np.stack([np.bincount(cell, weights=w * d[i] * d[j]) for i in range(d.shape[0])
                         for j in range(d.shape[0])]).reshape(d.shape[0], d.shape[0], -1)
    before = np.concatenate([np.zeros(per_cell.shape[:2] + (1,)), np.cumsum(per_cell, axis=2)[:, :, :-1]], axis=2)
    a = starts[cell]
    half = 0.5 * (x - a)
    nested_x = (a + half)[:, None] + half[:, None] * g                     # (q, p)
    dn = derivative(nested_x.ravel()).reshape(d.shape[0], x.size, gauss_points)
    partial = np.einsum("qp,iqp,jqp->ijq", half[:, None] * gw, dn, dn)
    psi = before[:, :, cell] + partial
    if from_right:
        total = per_cell.sum(axis=2)
        psi = total[:, :, None] - psi
    return psi


def inextensible_terms(quad, segs, dphi, ddphi, psi) -> dict:
    """Additions to the tensors of eq. (25) and the inertia tensor of the inextensible beam.

    Parameters
    ----------
    quad : piezobeam.rom.Quadrature
    segs : sequence of Segment
    dphi, ddphi : ndarray, shape (n, q)
        Phi_k' and Phi_k'' at the quadrature points.
    psi : ndarray, shape (n, n, q)
        :func:`cumulative_products` from the axially held end.

    Returns
    -------
    dict
        ``cubic`` (n, n, n, n) and ``parametric_quadratic`` (n, n, n) to add, N m^-3 and
        N V^-1 m^-2 (generalised); ``inertia`` (n, n, n, n), kg m^-2: the force
        N[m, i, k, l] p_i (p_k p_l'' + p_k' p_l').
    """
    ei = np.array([s.section.EI for s in segs])[quad.segment]
    m01 = np.array([s.section.moment_law[0, 1] for s in segs])[quad.segment]
    rho_a = np.array([s.section.rho_A for s in segs])[quad.segment]
    w = quad.weights
    curvature = np.einsum("q,mq,aq,bq,cq->mabc", w * ei, ddphi, ddphi, dphi, dphi)
    rotation = np.einsum("q,aq,bq,mq,cq->mabc", w * ei, ddphi, ddphi, dphi, dphi)
    cubic = _symmetrise_last3(curvature + rotation)
    own = np.einsum("q,kq,iq,jq->kij", w * m01, ddphi, dphi, dphi)      # Phi_k'' Phi_i' Phi_j'
    other = np.einsum("q,iq,jq,kq->kij", w * m01, ddphi, dphi, dphi)    # Phi_i'' Phi_j' Phi_k'
    parametric = -0.5 * (own + other + other.transpose(0, 2, 1))
    inertia = np.einsum("q,miq,klq->mikl", w * rho_a, psi, psi)
    return {"cubic": cubic, "parametric_quadratic": parametric, "inertia": inertia}
