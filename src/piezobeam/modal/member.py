"""One uniform Euler-Bernoulli member in closed form: dynamic stiffness, J0, basis functions.

A member of length L, stiffness EI and mass per length rho_A vibrating at omega obeys
eqs. (20)-(22), EI w'''' = omega^2 rho_A w, whose solutions are eq. (23) with
lambda^4 = rho_A omega^2 / EI.  With xi = x / L in [0, 1] and nu = lambda L, this module
works in units EI = L = 1: end displacements d = (w(0), w_xi(0), w(1), w_xi(1)) and the
conjugate end forces f = (w'''(0), -w''(0), -w'''(1), w''(1)) (xi derivatives), so that
f = k(nu) d; on (w, w') the physical matrix is EI / L^3 diag(1, L, 1, L) k diag(1, L, 1, L).

Two bases keep every expression free of overflow and cancellation:

* ``nu >= NU_SWITCH``: {cos nu xi, sin nu xi, e^(-nu xi), e^(-nu (1 - xi))}; the
  hyperbolic functions enter only through E = e^(-nu), so all terms stay O(1) (they are
  the classical entries, e.g. nu^3 (cos sinh + sin cosh) / (1 - cos cosh), multiplied
  above and below by 2 e^(-nu)).
* ``nu < NU_SWITCH``: the Krylov functions G_j(xi) = xi^(j-1) sum_k (nu xi)^(4k) / (4k+j-1)!,
  j = 1..4, i.e. (cosh + cos)/2, (sinh + sin)/(2 nu), (cosh - cos)/(2 nu^2),
  (sinh - sin)/(2 nu^3) summed as series; they tend to 1, xi, xi^2/2, xi^3/6 (the cubic
  Hermite limit) without the cancellation of 1 - cos cosh ~ nu^4/6.

``delta = (1 - cos nu cosh nu) / nu^4`` vanishes at the member's clamped-clamped
eigenvalues (the poles of k); it equals 2 (G3^2 - G2 G4).  :func:`clamped_count` is J0
of the Wittrick-Williams count.  The eigen-solver itself works with transfer matrices
built from the same Krylov functions (:mod:`._kernels`) on members short enough that
their J0 is 0 or 1; the closed forms here evaluate the eigenfunctions (:mod:`.shapes`)
and are the reference for the member matrix at any nu.
"""

from __future__ import annotations

from math import factorial

import numpy as np

__all__ = ["NU_SWITCH", "krylov", "member_stiffness", "clamped_count", "log_delta",
           "exponential_basis", "krylov_basis"]

NU_SWITCH = 1.5
_TERMS = 7  # (1.5^4)^7 / 28! < 1e-24
_INV_FACT = np.array([[1.0 / factorial(4 * k + j) for k in range(_TERMS)] for j in range(4)])


def krylov(nu, xi=1.0) -> np.ndarray:
    """Krylov functions G_1..G_4 at xi.

    Parameters
    ----------
    nu, xi : array_like
        Broadcast together; intended for nu * xi <= NU_SWITCH.

    Returns
    -------
    ndarray, shape broadcast(nu, xi).shape + (4,)
    """
    nu, xi = np.broadcast_arrays(np.asarray(nu, float), np.asarray(xi, float))
    u4 = (nu * xi) ** 4
    out = np.empty(nu.shape + (4,))
    power = np.ones_like(xi)
    for j in range(4):
        acc = np.full(nu.shape, _INV_FACT[j, -1])
        for k in range(_TERMS - 2, -1, -1):
            acc = acc * u4 + _INV_FACT[j, k]
        out[..., j] = power * acc
        power = power * xi
    return out


def _stiffness_exponential(nu):
    c, s, e = np.cos(nu), np.sin(nu), np.exp(-nu)
    e2 = e * e
    den = 2.0 * e - c * (1.0 + e2)  # 2 e^-nu (1 - cos cosh)
    n2, n3 = nu * nu, nu**3
    k11 = n3 * (c * (1.0 - e2) + s * (1.0 + e2)) / den
    k12 = n2 * s * (1.0 - e2) / den
    k13 = -n3 * (1.0 - e2 + 2.0 * e * s) / den
    k14 = n2 * (1.0 + e2 - 2.0 * e * c) / den
    k22 = nu * (s * (1.0 + e2) - c * (1.0 - e2)) / den
    k24 = nu * (1.0 - e2 - 2.0 * e * s) / den
    return k11, k12, k13, k14, k22, k24


def _stiffness_krylov(nu):
    g1, g2, g3, g4 = np.moveaxis(krylov(nu), -1, 0)
    t = nu**4
    det = g3 * g3 - g2 * g4
    return ((g1 * g2 - t * g3 * g4) / det, (g2 * g2 - g1 * g3) / det, -g2 / det,
            g3 / det, (g2 * g3 - g1 * g4) / det, g4 / det)


def member_stiffness(nu) -> np.ndarray:
    """Dimensionless dynamic stiffness entries of a uniform member.

    Parameters
    ----------
    nu : array_like
        lambda L >= 0.

    Returns
    -------
    ndarray, shape (6,) + nu.shape
        (k11, k12, k13, k14, k22, k24); the full symmetric matrix is
        [[k11, k12, k13, k14], [k12, k22, -k14, k24], [k13, -k14, k11, -k12],
        [k14, k24, -k12, k22]].  At nu = 0: (12, 6, -12, 6, 4, 2).
    """
    nu = np.asarray(nu, float)
    small = nu < NU_SWITCH
    out = np.empty((6,) + nu.shape)
    if np.any(small):
        out[:, small] = _stiffness_krylov(nu[small])
    if not np.all(small):
        out[:, ~small] = _stiffness_exponential(nu[~small])
    return out


def member_matrix(nu) -> np.ndarray:
    """The full 4 x 4 dimensionless member matrix, shape nu.shape + (4, 4)."""
    k11, k12, k13, k14, k22, k24 = member_stiffness(nu)
    rows = [[k11, k12, k13, k14], [k12, k22, -k14, k24], [k13, -k14, k11, -k12], [k14, k24, -k12, k22]]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def log_delta(nu) -> tuple[np.ndarray, np.ndarray]:
    """sign and log|.| of delta(nu) = (1 - cos nu cosh nu) / nu^4, without overflow.

    Returns
    -------
    sign, log_abs : ndarray, shape nu.shape
    """
    nu = np.asarray(nu, float)
    small = nu < NU_SWITCH
    value = np.empty(nu.shape)
    logscale = np.zeros(nu.shape)
    if np.any(small):
        g = krylov(nu[small])
        value[small] = 2.0 * (g[..., 2] ** 2 - g[..., 1] * g[..., 3])
    if not np.all(small):
        x = nu[~small]
        value[~small] = 2.0 * np.exp(-x) - np.cos(x) * (1.0 + np.exp(-2.0 * x))
        logscale[~small] = x - np.log(2.0) - 4.0 * np.log(x)
    with np.errstate(divide="ignore"):
        return np.sign(value), np.log(np.abs(value)) + logscale


def clamped_count(nu) -> np.ndarray:
    """J0 of one member: its clamped-clamped eigenvalues below nu (Wittrick-Williams).

    j = i - (1 - (-1)^i sgn(1 - cos nu cosh nu)) / 2 with i = floor(nu / pi), from the
    frequency equation cos nu cosh nu = 1 (roots 4.730, 7.853, 10.996, ...).
    """
    nu = np.asarray(nu, float)
    i = np.floor(nu / np.pi)
    sign, _ = log_delta(nu)
    parity = np.where(i % 2 == 0, 1.0, -1.0)
    return (i - 0.5 * (1.0 - parity * sign)).astype(np.int64)


def exponential_basis(nu, xi, derivative: int = 0) -> np.ndarray:
    """d^n/dxi^n of (cos nu xi, sin nu xi, e^(-nu xi), e^(-nu (1 - xi))).

    Returns
    -------
    ndarray, shape broadcast(nu, xi).shape + (4,)
    """
    nu, xi = np.broadcast_arrays(np.asarray(nu, float), np.asarray(xi, float))
    arg = nu * xi
    c, s = np.cos(arg), np.sin(arg)
    trig = [(c, s), (-s, c), (-c, -s), (s, -c)][derivative]
    scale = nu**derivative
    return np.stack([scale * trig[0], scale * trig[1],
                     (-nu) ** derivative * np.exp(-arg), scale * np.exp(arg - nu)], axis=-1)


def krylov_basis(nu, xi, derivative: int = 0) -> np.ndarray:
    """d^n/dxi^n of (G1, G2, G3, G4): G1' = nu^4 G4, G2' = G1, G3' = G2, G4' = G3.

    Returns
    -------
    ndarray, shape broadcast(nu, xi).shape + (4,)
    """
    g = krylov(nu, xi)
    t = np.broadcast_to(np.asarray(nu, float) ** 4, g.shape[:-1])
    for _ in range(derivative):
        g = np.stack([t * g[..., 3], g[..., 0], g[..., 1], g[..., 2]], axis=-1)
    return g
