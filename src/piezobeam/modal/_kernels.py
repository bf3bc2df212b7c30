"""Compiled inner loops: the Wittrick-Williams count and the eigen-determinant.

The block elimination of K(omega) is carried out on *frames* instead of Schur
complements.  The part of the beam left of node i (supports included) admits a
two-dimensional set of node states s = (w, theta, g_w, g_theta) -- displacements and the
forces needed to hold them, g = Z_i d with Z_i the part's condensed dynamic stiffness.
It is stored as an orthonormal 4 x 2 basis Y = [U; V] (Z_i = V U^-1), carried across a
member by its transfer matrix and re-orthonormalised (modified Gram-Schmidt, positive
diagonal).  Z_i has poles (eigenvalues of the part clamped at node i); Y has none, so
nothing is lost in cancellation when such a pole lies close to a natural frequency.

Elimination order: nodes 0 .. j-1 from the left, N .. j+1 from the right, node j last.
Pivots (Sylvester: inertia(S) = inertia(U^T S U)):

    left  node i < j : S = Z_i + K_LL(member i)       -> U^T (V + K_LL U)
    right node i > j : S = Z_i + K_RR(member i-1)     -> U^T (V + K_RR U)
    node j           : S = Z_j^left + Z_j^right       (U well conditioned there)

j is the interior node where both frames' U are best conditioned.  The determinant
D(omega) = det [[U_L, -U_R], [V_L, V_R]] at a fixed node vanishes exactly at the natural
frequencies, is continuous in omega and has no poles: the root polisher works on it.

Units: global states are scaled (theta by L_ref, forces by L_ref^3 / EI_ref); member m
works in xi = x / L_m with EI = L = 1, state_local = C_m state_global,
C_m = diag(1, l_m, l_m^3 / e_m, l_m^2 / e_m), l_m = L_m / L_ref, e_m = EI_m / EI_ref.
Members must have nu < 4 (no clamped-clamped eigenvalue, J0 = 0), which the caller
guarantees by subdividing.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["count_and_determinant", "node_states", "BC_CODES"]

_TERMS = 12  # (4^4)^12 / 48! < 1e-32
_INV_FACT = np.array([[1.0 / math.factorial(4 * k + j) for k in range(_TERMS)] for j in range(4)])
BC_CODES = {"clamped": 0, "free": 1, "pinned": 2, "sliding": 3}


@njit(cache=True)
def _krylov(nu):
    u4 = nu**4
    out = [0.0, 0.0, 0.0, 0.0]
    for j in range(4):
        acc = _INV_FACT[j, _TERMS - 1]
        for k in range(_TERMS - 2, -1, -1):
            acc = acc * u4 + _INV_FACT[j, k]
        out[j] = acc
    return out[0], out[1], out[2], out[3]


@njit(cache=True)
def _member(nu, ell, e, T):
    """Fill T with the global-scaled transfer matrix (left state -> right state, g = -f_L).

    Returns the scaled clamped-end blocks (k11, k12, k22) of the member matrix.
    """
    g1, g2, g3, g4 = _krylov(nu)
    t = nu**4
    T[0, 0], T[0, 1], T[0, 2], T[0, 3] = g1, g2, -g4, g3
    T[1, 0], T[1, 1], T[1, 2], T[1, 3] = t * g4, g1, -g3, g2
    T[2, 0], T[2, 1], T[2, 2], T[2, 3] = -t * g2, -t * g3, g1, -t * g4
    T[3, 0], T[3, 1], T[3, 2], T[3, 3] = t * g3, t * g4, -g2, g1
    c1, c2, c3 = ell, ell**3 / e, ell**2 / e
    # T <- C^-1 T C with C = diag(1, c1, c2, c3)
    T[0, 1] *= c1
    T[0, 2] *= c2
    T[0, 3] *= c3
    T[1, 0] /= c1
    T[1, 2] *= c2 / c1
    T[1, 3] *= c3 / c1
    T[2, 0] /= c2
    T[2, 1] *= c1 / c2
    T[2, 3] *= c3 / c2
    T[3, 0] /= c3
    T[3, 1] *= c1 / c3
    T[3, 2] *= c2 / c3
    det = g3 * g3 - g2 * g4
    k11 = (g1 * g2 - t * g3 * g4) / det * e / ell**3
    k12 = (g2 * g2 - g1 * g3) / det * e / ell**2
    k22 = (g2 * g3 - g1 * g4) / det * e / ell
    return k11, k12, k22


@njit(cache=True)
def _support(code, Y):
    """Fill Y with the frame of the admissible states at a support: columns (U; V)."""
    Y[:, :] = 0.0
    if code == 0:      # clamped: d = 0
        Y[2, 0] = 1.0
        Y[3, 1] = 1.0
    elif code == 1:    # free: g = 0
        Y[0, 0] = 1.0
        Y[1, 1] = 1.0
    elif code == 2:    # pinned: w = 0, g_theta = 0
        Y[1, 0] = 1.0
        Y[2, 1] = 1.0
    else:              # sliding: theta = 0, g_w = 0
        Y[0, 0] = 1.0
        Y[3, 1] = 1.0


@njit(cache=True)
def _apply(T, Y, out, sign):
    """out = S T S Y with S = diag(1, sign, 1, sign) (sign = -1: the inverse transfer)."""
    for c in range(2):
        y0, y1, y2, y3 = Y[0, c], sign * Y[1, c], Y[2, c], sign * Y[3, c]
        out[0, c] = T[0, 0] * y0 + T[0, 1] * y1 + T[0, 2] * y2 + T[0, 3] * y3
        out[1, c] = sign * (T[1, 0] * y0 + T[1, 1] * y1 + T[1, 2] * y2 + T[1, 3] * y3)
        out[2, c] = T[2, 0] * y0 + T[2, 1] * y1 + T[2, 2] * y2 + T[2, 3] * y3
        out[3, c] = sign * (T[3, 0] * y0 + T[3, 1] * y1 + T[3, 2] * y2 + T[3, 3] * y3)


@njit(cache=True)
def _orthonormalise(Y, R):
    """Y <- Q, R <- upper triangular with positive diagonal, Y_in = Q R (two MGS passes)."""
    R[0, 0] = R[0, 1] = R[1, 0] = R[1, 1] = 0.0
    for _ in range(2):
        n0 = math.sqrt(Y[0, 0] ** 2 + Y[1, 0] ** 2 + Y[2, 0] ** 2 + Y[3, 0] ** 2)
        for i in range(4):
            Y[i, 0] /= n0
        dot = Y[0, 0] * Y[0, 1] + Y[1, 0] * Y[1, 1] + Y[2, 0] * Y[2, 1] + Y[3, 0] * Y[3, 1]
        for i in range(4):
            Y[i, 1] -= dot * Y[i, 0]
        n1 = math.sqrt(Y[0, 1] ** 2 + Y[1, 1] ** 2 + Y[2, 1] ** 2 + Y[3, 1] ** 2)
        for i in range(4):
            Y[i, 1] /= n1
        # accumulate: R_total = R_pass @ R_total
        r00, r01, r11 = R[0, 0], R[0, 1], R[1, 1]
        if r00 == 0.0:
            R[0, 0], R[0, 1], R[1, 1] = n0, dot, n1
        else:
            R[0, 0], R[0, 1], R[1, 1] = n0 * r00, n0 * r01 + dot * r11, n1 * r11


@njit(cache=True)
def _negatives(a, b, d):
    det = a * d - b * b
    if det < 0.0:
        return 1
    if det > 0.0:
        return 2 if a + d < 0.0 else 0
    return 1 if a + d < 0.0 else 0


@njit(cache=True)
def _pivot_negatives(Y, k11, k12, k22):
    """Negative eigenvalues of U^T (V + K U), K = [[k11, k12], [k12, k22]]."""
    u00, u01, u10, u11 = Y[0, 0], Y[0, 1], Y[1, 0], Y[1, 1]
    w00 = Y[2, 0] + k11 * u00 + k12 * u10
    w01 = Y[2, 1] + k11 * u01 + k12 * u11
    w10 = Y[3, 0] + k12 * u00 + k22 * u10
    w11 = Y[3, 1] + k12 * u01 + k22 * u11
    a = u00 * w00 + u10 * w10
    d = u01 * w01 + u11 * w11
    b = 0.5 * (u00 * w01 + u10 * w11 + u01 * w00 + u11 * w10)
    return _negatives(a, b, d)


@njit(cache=True)
def _sweeps(omega, lam, ell, e, left, right, frames, rfac, negl, negr, T, k):
    """Forward and backward frames at every node for one omega (fills the arrays).

    T (m, 4, 4) and k (m, 3) are work arrays for the members' transfer matrices and blocks.
    """
    m = lam.size
    sw = math.sqrt(omega)
    _support(left, frames[0, 0])
    for i in range(m):
        k[i, 0], k[i, 1], k[i, 2] = _member(sw * lam[i], ell[i], e[i], T[i])
        negl[i] = _pivot_negatives(frames[0, i], k[i, 0], k[i, 1], k[i, 2])
        _apply(T[i], frames[0, i], frames[0, i + 1], 1.0)
        _orthonormalise(frames[0, i + 1], rfac[0, i])
    _support(right, frames[1, m])
    for i in range(m - 1, -1, -1):
        negr[i + 1] = _pivot_negatives(frames[1, i + 1], k[i, 0], -k[i, 1], k[i, 2])
        _apply(T[i], frames[1, i + 1], frames[1, i], -1.0)
        _orthonormalise(frames[1, i], rfac[1, i])


@njit(cache=True)
def _workspace(m):
    return (np.empty((2, m + 1, 4, 2)), np.empty((2, m, 2, 2)), np.zeros(m + 1, dtype=np.int64),
            np.zeros(m + 1, dtype=np.int64), np.empty((m, 4, 4)), np.empty((m, 3)))


@njit(cache=True)
def _conditioning(Y):
    det = Y[0, 0] * Y[1, 1] - Y[0, 1] * Y[1, 0]
    return abs(det) / (Y[0, 0] ** 2 + Y[0, 1] ** 2 + Y[1, 0] ** 2 + Y[1, 1] ** 2)


@njit(cache=True)
def _best_node(frames):
    """Interior node j maximising the worst conditioning of every U the count relies on.

    The count at j uses the left pivots at nodes 1 .. j-1, the right pivots at j+1 .. m-1
    (the supports' own pivots are exact) and both frames at j; a U singular to rounding
    (a sub-structure eigenvalue within rounding of omega) would make its pivot's sign
    arbitrary.
    """
    m = frames.shape[1] - 1
    suffix = np.empty(m + 1)
    suffix[m] = 1.0
    suffix[m - 1] = 1.0
    for i in range(m - 2, -1, -1):
        suffix[i] = min(suffix[i + 1], _conditioning(frames[1, i + 1]))
    best, node, prefix = -1.0, 1, 1.0
    for j in range(1, m):
        if j > 1:
            prefix = min(prefix, _conditioning(frames[0, j - 1]))
        q = min(prefix, suffix[j], _conditioning(frames[0, j]), _conditioning(frames[1, j]))
        if q > best:
            best, node = q, j
    return node


@njit(cache=True)
def _impedance(Y):
    """Z = V U^-1 (2 x 2)."""
    det = Y[0, 0] * Y[1, 1] - Y[0, 1] * Y[1, 0]
    i00, i01, i10, i11 = Y[1, 1] / det, -Y[0, 1] / det, -Y[1, 0] / det, Y[0, 0] / det
    return (Y[2, 0] * i00 + Y[2, 1] * i10, Y[2, 0] * i01 + Y[2, 1] * i11,
            Y[3, 0] * i00 + Y[3, 1] * i10, Y[3, 0] * i01 + Y[3, 1] * i11)


@njit(cache=True)
def _match(frames, j, A):
    """Fill A with [[U_L, -U_R], [V_L, V_R]] at node j."""
    for r in range(4):
        s = -1.0 if r < 2 else 1.0
        for c in range(2):
            A[r, c] = frames[0, j, r, c]
            A[r, c + 2] = s * frames[1, j, r, c]


@njit(cache=True)
def _det4(A):
    """Determinant of a 4 x 4 matrix by Gaussian elimination with partial pivoting (A destroyed)."""
    det = 1.0
    for k in range(4):
        p = k
        for r in range(k + 1, 4):
            if abs(A[r, k]) > abs(A[p, k]):
                p = r
        if A[p, k] == 0.0:
            return 0.0
        if p != k:
            for c in range(4):
                A[k, c], A[p, c] = A[p, c], A[k, c]
            det = -det
        det *= A[k, k]
        for r in range(k + 1, 4):
            f = A[r, k] / A[k, k]
            for c in range(k, 4):
                A[r, c] -= f * A[k, c]
    return det


@njit(cache=True)
def count_and_determinant(omega, lam, ell, e, left, right, nodes, counts, dets, used):
    """N(omega) (Wittrick-Williams, J0 = 0) and D(omega) at the given nodes (-1: best node).

    Parameters
    ----------
    omega : ndarray, shape (n,)
    lam : ndarray, shape (m,)
        nu / sqrt(omega) of each member.
    ell, e : ndarray, shape (m,)
        L_m / L_ref and EI_m / EI_ref.
    left, right : int
        Support codes (BC_CODES).
    nodes : ndarray of int, shape (n,)
        Interior node for D (1 .. m-1), or -1 for the best-conditioned one.
    counts, dets, used : ndarray, shape (n,)
        Outputs: N, D, the node used for D.
    """
    m = lam.size
    frames, rfac, negl, negr, T, kw = _workspace(m)
    A = np.empty((4, 4))
    for k in range(omega.size):
        _sweeps(omega[k], lam, ell, e, left, right, frames, rfac, negl, negr, T, kw)
        j = _best_node(frames)
        zl = _impedance(frames[0, j])
        zr = _impedance(frames[1, j])
        a, d = zl[0] + zr[0], zl[3] + zr[3]
        b = 0.5 * (zl[1] + zl[2] + zr[1] + zr[2])
        n = _negatives(a, b, d)
        for i in range(j):
            n += negl[i]
        for i in range(j + 1, m + 1):
            n += negr[i]
        counts[k] = n
        jd = j if nodes[k] < 0 else nodes[k]
        _match(frames, jd, A)
        dets[k] = _det4(A)
        used[k] = jd


@njit(cache=True)
def node_states(omega, lam, ell, e, left, right):
    """Displacements (w, theta) at every node of the eigenfunction at a natural frequency.

    Returns
    -------
    ndarray, shape (m + 1, 2)
        Unit-norm nodal vector; the left and right frames meet at the best node, and the
        coefficients are carried outwards by back-substitution through the R factors.
    """
    m = lam.size
    frames, rfac, negl, negr, T, kw = _workspace(m)
    _sweeps(omega, lam, ell, e, left, right, frames, rfac, negl, negr, T, kw)
    j = _best_node(frames)
    A = np.empty((4, 4))
    _match(frames, j, A)
    _, _, vt = np.linalg.svd(A)
    null = vt[3]
    out = np.empty((m + 1, 2))
    c = null[:2].copy()
    for i in range(j, -1, -1):
        if i < j:
            R = rfac[0, i]
            c1 = c[1] / R[1, 1]
            c0 = (c[0] - R[0, 1] * c1) / R[0, 0]
            c[0], c[1] = c0, c1
        out[i, 0] = frames[0, i, 0, 0] * c[0] + frames[0, i, 0, 1] * c[1]
        out[i, 1] = frames[0, i, 1, 0] * c[0] + frames[0, i, 1, 1] * c[1]
    c = null[2:].copy()
    for i in range(j + 1, m + 1):
        R = rfac[1, i - 1]
        # backward sweep: T^-1 Y_(i) = Y_(i-1) R_(i-1)  =>  c_(i) = R_(i-1)^-1 c_(i-1)
        c1 = c[1] / R[1, 1]
        c0 = (c[0] - R[0, 1] * c1) / R[0, 0]
        c[0], c[1] = c0, c1
        out[i, 0] = frames[1, i, 0, 0] * c[0] + frames[1, i, 0, 1] * c[1]
        out[i, 1] = frames[1, i, 1, 0] * c[0] + frames[1, i, 1, 1] * c[1]
    return out / math.sqrt(np.sum(out**2))
