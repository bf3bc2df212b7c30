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

A member is the beam between two neighbouring nodes; it may contain several uniform
pieces (segment joints need not be nodes), and its transfer matrix is the product of
theirs.  Its clamped-end blocks follow from the transfer matrix [[A, B], [C, D]]:
K_LL = B^-1 A and K_RR = D B^-1.  J0 of a uniform member is the closed form of
:func:`.member.clamped_count`; for a member of several pieces it is read from det B,
which changes sign at each clamped-clamped eigenvalue (the mesh keeps such members below
their second one, :meth:`~.assembly.SegmentedBeam.mesh`).

Units: global states are scaled (theta by L_ref, forces by L_ref^3 / EI_ref); a piece
works in xi = x / L_p with EI = L = 1, state_local = C_p state_global,
C_p = diag(1, l_p, l_p^3 / e_p, l_p^2 / e_p), l_p = L_p / L_ref, e_p = EI_p / EI_ref.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["count_and_determinant", "piece_displacements", "BC_CODES"]

_TERMS = 12  # (4^4)^12 / 48! < 1e-32
_INV_FACT = np.array([[1.0 / math.factorial(4 * k + j) for k in range(_TERMS)] for j in range(4)])
BC_CODES = {"clamped": 0, "free": 1, "pinned": 2, "sliding": 3}
_internal = njit(cache=True, no_cpython_wrapper=True)  # helpers called only from compiled code


@_internal
def _krylov(nu):
    u4 = nu**4
    g1 = g2 = g3 = g4 = 0.0
    for k in range(_TERMS - 1, -1, -1):
        g1 = g1 * u4 + _INV_FACT[0, k]
        g2 = g2 * u4 + _INV_FACT[1, k]
        g3 = g3 * u4 + _INV_FACT[2, k]
        g4 = g4 * u4 + _INV_FACT[3, k]
    return g1, g2, g3, g4


@_internal
def _piece(nu, ell, e, T):
    """Fill T with a uniform piece's global-scaled transfer matrix (left (d, g = -f_L) -> right (d, f_R))."""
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


@_internal
def _matmul(A, B, out):
    """out = A @ B for 4 x 4 A and 4 x k B (out must not alias A or B)."""
    for i in range(4):
        for j in range(B.shape[1]):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j] + A[i, 3] * B[3, j]


@_internal
def _copy(src, dst):
    for i in range(4):
        for j in range(4):
            dst[i, j] = src[i, j]


@_internal
def _member(first, stop, sw, lam, ell, e, tf, tb, kl, kr, P, W):
    """Transfer matrices of the member made of pieces first..stop-1, and its end blocks.

    tf = T_k ... T_1 (forward), tb = S (T_1 ... T_k) S with S = diag(1, -1, 1, -1)
    (backward: right part's state (d, g) at the right node -> at the left node);
    kl, kr = (K11, K12, K22) of K_LL = B^-1 A and K_RR = D B^-1.

    Returns J0, the member's clamped-clamped eigenvalues below omega: the closed form for
    a uniform member; for one of several pieces, from det B (positive at omega = 0, it
    changes sign at each), the mesh keeping such a member below its second.
    """
    _piece(sw * lam[first], ell[first], e[first], tf)
    _copy(tf, W)
    for p in range(first + 1, stop):
        _piece(sw * lam[p], ell[p], e[p], P)
        _matmul(P, tf, tb)
        _copy(tb, tf)
        _matmul(W, P, tb)
        _copy(tb, W)
    for i in range(4):
        for j in range(4):
            tb[i, j] = W[i, j] if (i + j) % 2 == 0 else -W[i, j]
    a00, a01, a10, a11 = tf[0, 0], tf[0, 1], tf[1, 0], tf[1, 1]
    b00, b01, b10, b11 = tf[0, 2], tf[0, 3], tf[1, 2], tf[1, 3]
    d00, d01, d10, d11 = tf[2, 2], tf[2, 3], tf[3, 2], tf[3, 3]
    det = b00 * b11 - b01 * b10
    i00, i01, i10, i11 = b11 / det, -b01 / det, -b10 / det, b00 / det
    kl[0] = i00 * a00 + i01 * a10
    kl[1] = 0.5 * (i00 * a01 + i01 * a11 + i10 * a00 + i11 * a10)
    kl[2] = i10 * a01 + i11 * a11
    kr[0] = d00 * i00 + d01 * i10
    kr[1] = 0.5 * (d00 * i01 + d01 * i11 + d10 * i00 + d11 * i10)
    kr[2] = d10 * i01 + d11 * i11
    if stop - first == 1:
        return _clamped_count(sw * lam[first], det)
    return 1 if det < 0.0 else 0


@_internal
def _clamped_count(nu, det_b):
    """J0 of a uniform member: i - (1 - (-1)^i sgn(1 - cos nu cosh nu)) / 2, i = floor(nu / pi).

    The closed form from the frequency equation cos nu cosh nu = 1 (Wittrick & Williams);
    sgn(1 - cos nu cosh nu) is the sign of det B, which avoids its cancellation at small nu.
    """
    i = int(math.floor(nu / math.pi))
    sgn = 1 if det_b > 0.0 else -1
    parity = 1 if i % 2 == 0 else -1
    return i - (1 - parity * sgn) // 2


@_internal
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


@_internal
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


@_internal
def _negatives(a, b, d):
    det = a * d - b * b
    if det < 0.0:
        return 1
    if det > 0.0:
        return 2 if a + d < 0.0 else 0
    return 1 if a + d < 0.0 else 0


@_internal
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


@_internal
def _sweeps(omega, lam, ell, e, starts, left, right, ws):
    """Forward and backward frames at every node for one omega (fills the workspace).

    Returns J0, the sum of the members' clamped-clamped eigenvalues below omega.
    """
    frames, rfac, negl, negr, tf, tb, kl, kr, P, W = ws
    m = starts.size - 1
    sw = math.sqrt(omega)
    j0 = 0
    for i in range(m):
        j0 += _member(starts[i], starts[i + 1], sw, lam, ell, e, tf[i], tb[i], kl[i], kr[i], P, W)
    _support(left, frames[0, 0])
    for i in range(m):
        negl[i] = _pivot_negatives(frames[0, i], kl[i, 0], kl[i, 1], kl[i, 2])
        _matmul(tf[i], frames[0, i], frames[0, i + 1])
        _orthonormalise(frames[0, i + 1], rfac[0, i])
    _support(right, frames[1, m])
    for i in range(m - 1, -1, -1):
        negr[i + 1] = _pivot_negatives(frames[1, i + 1], kr[i, 0], kr[i, 1], kr[i, 2])
        _matmul(tb[i], frames[1, i + 1], frames[1, i])
        _orthonormalise(frames[1, i], rfac[1, i])
    return j0


@_internal
def _workspace(m):
    return (np.empty((2, m + 1, 4, 2)), np.empty((2, m, 2, 2)), np.zeros(m + 1, dtype=np.int64),
            np.zeros(m + 1, dtype=np.int64), np.empty((m, 4, 4)), np.empty((m, 4, 4)),
            np.empty((m, 3)), np.empty((m, 3)), np.empty((4, 4)), np.empty((4, 4)))


@_internal
def _conditioning(Y):
    det = Y[0, 0] * Y[1, 1] - Y[0, 1] * Y[1, 0]
    return abs(det) / (Y[0, 0] ** 2 + Y[0, 1] ** 2 + Y[1, 0] ** 2 + Y[1, 1] ** 2)


@_internal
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


@_internal
def _impedance(Y):
    """Z = V U^-1 (2 x 2)."""
    det = Y[0, 0] * Y[1, 1] - Y[0, 1] * Y[1, 0]
    i00, i01, i10, i11 = Y[1, 1] / det, -Y[0, 1] / det, -Y[1, 0] / det, Y[0, 0] / det
    return (Y[2, 0] * i00 + Y[2, 1] * i10, Y[2, 0] * i01 + Y[2, 1] * i11,
            Y[3, 0] * i00 + Y[3, 1] * i10, Y[3, 0] * i01 + Y[3, 1] * i11)


@_internal
def _match(frames, j, A):
    """Fill A with [[U_L, -U_R], [V_L, V_R]] at node j."""
    for r in range(4):
        s = -1.0 if r < 2 else 1.0
        for c in range(2):
            A[r, c] = frames[0, j, r, c]
            A[r, c + 2] = s * frames[1, j, r, c]


@_internal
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


@_internal
def _null4(A):
    """Unit null vector of a (numerically) singular 4 x 4 matrix: LU with complete pivoting."""
    cols = np.arange(4)
    for k in range(3):
        p, q, big = k, k, -1.0
        for r in range(k, 4):
            for c in range(k, 4):
                if abs(A[r, c]) > big:
                    p, q, big = r, c, abs(A[r, c])
        for c in range(4):
            A[k, c], A[p, c] = A[p, c], A[k, c]
        for r in range(4):
            A[r, k], A[r, q] = A[r, q], A[r, k]
        cols[k], cols[q] = cols[q], cols[k]
        for r in range(k + 1, 4):
            f = A[r, k] / A[k, k]
            for c in range(k, 4):
                A[r, c] -= f * A[k, c]
    y = np.zeros(4)
    y[3] = 1.0
    for k in range(2, -1, -1):
        acc = 0.0
        for c in range(k + 1, 4):
            acc += A[k, c] * y[c]
        y[k] = -acc / A[k, k]
    norm = math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2 + y[3] ** 2)
    out = np.empty(4)
    for k in range(4):
        out[cols[k]] = y[k] / norm
    return out


@njit(cache=True)
def count_and_determinant(omega, lam, ell, e, starts, left, right, nodes, counts, dets, used):
    """N(omega) = J0 + s{K} (Wittrick-Williams) and D(omega) at the given nodes (-1: best node).

    Parameters
    ----------
    omega : ndarray, shape (n,)
    lam : ndarray, shape (p,)
        nu / sqrt(omega) of each piece.
    ell, e : ndarray, shape (p,)
        L_p / L_ref and EI_p / EI_ref.
    starts : ndarray of int, shape (m + 1,)
        Member i consists of pieces starts[i] .. starts[i+1] - 1.
    left, right : int
        Support codes (BC_CODES).
    nodes : ndarray of int, shape (n,)
        Interior node for D (1 .. m-1), or -1 for the best-conditioned one.
    counts, dets, used : ndarray, shape (n,)
        Outputs: N, D, the node used for D.
    """
    m = starts.size - 1
    ws = _workspace(m)
    frames, negl, negr = ws[0], ws[2], ws[3]
    A = np.empty((4, 4))
    for k in range(omega.size):
        n = _sweeps(omega[k], lam, ell, e, starts, left, right, ws)
        j = _best_node(frames)
        zl = _impedance(frames[0, j])
        zr = _impedance(frames[1, j])
        a, d = zl[0] + zr[0], zl[3] + zr[3]
        b = 0.5 * (zl[1] + zl[2] + zr[1] + zr[2])
        n += _negatives(a, b, d)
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
def piece_displacements(omega, lam, ell, e, starts, left, right):
    """(w, theta L_ref) at every piece end of the eigenfunction at a natural frequency.

    The left and right frames meet at the best node, where the null vector of
    [[U_L, -U_R], [V_L, V_R]] gives the state; back-substitution through the R factors
    carries it to every node, and the pieces' transfer matrices inside each member.

    Returns
    -------
    ndarray, shape (p + 1, 2)
        Scaled to unit norm at the nodes.
    """
    m = starts.size - 1
    ws = _workspace(m)
    frames, rfac = ws[0], ws[1]
    _sweeps(omega, lam, ell, e, starts, left, right, ws)
    j = _best_node(frames)
    A = np.empty((4, 4))
    _match(frames, j, A)
    null = _null4(A)
    states = np.empty((m + 1, 4))
    c = np.array([null[0], null[1]])
    for i in range(j, -1, -1):
        if i < j:
            R = rfac[0, i]
            c1 = c[1] / R[1, 1]
            c[0], c[1] = (c[0] - R[0, 1] * c1) / R[0, 0], c1
        for r in range(4):
            states[i, r] = frames[0, i, r, 0] * c[0] + frames[0, i, r, 1] * c[1]
    c = np.array([null[2], null[3]])
    for i in range(j + 1, m + 1):
        R = rfac[1, i - 1]  # backward sweep: Tb Y_i = Y_(i-1) R_(i-1)
        c1 = c[1] / R[1, 1]
        c[0], c[1] = (c[0] - R[0, 1] * c1) / R[0, 0], c1
        for r in range(4):
            s = 1.0 if r < 2 else -1.0  # the right part's force is minus the left part's
            states[i, r] = s * (frames[1, i, r, 0] * c[0] + frames[1, i, r, 1] * c[1])
    norm = 0.0
    for i in range(m + 1):
        norm += states[i, 0] ** 2 + states[i, 1] ** 2
    norm = math.sqrt(norm)
    out = np.empty((lam.size + 1, 2))
    P = np.empty((4, 4))
    sw = math.sqrt(omega)
    for i in range(m):
        s0, s1, s2, s3 = states[i, 0], states[i, 1], states[i, 2], states[i, 3]
        for p in range(starts[i], starts[i + 1]):
            out[p, 0], out[p, 1] = s0 / norm, s1 / norm
            _piece(sw * lam[p], ell[p], e[p], P)
            s0, s1, s2, s3 = (P[0, 0] * s0 + P[0, 1] * s1 + P[0, 2] * s2 + P[0, 3] * s3,
                              P[1, 0] * s0 + P[1, 1] * s1 + P[1, 2] * s2 + P[1, 3] * s3,
                              P[2, 0] * s0 + P[2, 1] * s1 + P[2, 2] * s2 + P[2, 3] * s3,
                              P[3, 0] * s0 + P[3, 1] * s1 + P[3, 2] * s2 + P[3, 3] * s3)
    out[lam.size, 0], out[lam.size, 1] = states[m, 0] / norm, states[m, 1] / norm
    return out
