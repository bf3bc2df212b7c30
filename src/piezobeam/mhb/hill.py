"""Stability of a periodic state by Hill's method.

A perturbation y = e^(lambda t) z(tau) of the state obeys, in the harmonic coefficients of z,

    (lambda^2 Delta_2 + lambda Delta_1 + J) z = 0,
    Delta_2 = I (x) M,   Delta_1 = 2 Omega nabla (x) M + I (x) D,

J being the balance Jacobian dR/dx.  For a model with rate terms (``rates`` >= 1) the
effective periodic matrices M + df/da(t) and D + df/dv(t) replace M and D:

    Delta_2 = I (x) M + T[df/da],
    Delta_1 = 2 Omega (nabla (x) M + T[df/da] nabla) + I (x) D + T[df/dv],

T[g] = P diag(g) S the harmonic (Toeplitz) matrix of a periodic coefficient.  Of its
2 n (2H+1) eigenvalues, the 2n Floquet exponents are those whose eigenvectors are centred on
harmonic 0: each eigenvector is written in the complex harmonics e^(i k tau), k = -H..H, its
weight centroid is computed, and the exponents with the smallest |centroid| are taken
(near-ties broken towards |Im lambda| <= Omega / 2), skipping copies lambda + i j Omega
(j != 0) of one already taken (at a period doubling two copies sit at centroid +-1/2).
Floquet multipliers are exp(lambda T), T = 2 pi / Omega.  Large Hill matrices (FE models)
are not solved in full: shift-invert Arnoldi gives the eigenvalues nearest zero (all those
within |lambda| < Omega), among them the least damped exponents that decide stability, and
the sign of det dR/dx checks that no real positive exponent lies outside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .._frequency import keyword_arguments
from ..errors import ParameterError

__all__ = ["floquet_exponents", "hill_spectrum", "HillInfo", "multipliers", "GROWTH_TOLERANCE"]

GROWTH_TOLERANCE = 1e-10  # an exponent with Re lambda > GROWTH_TOLERANCE * Omega counts as unstable
DENSE_LIMIT = 160         # largest Hill matrix solved in full
NEAREST = 16              # eigenvalues nearest zero computed for larger ones (doubled until |lambda| >= Omega)
MAX_NEAREST = 128         # beyond this many, the full spectrum


def _dense(a):
    return a.toarray() if sp.issparse(a) else np.asarray(a)


def _centroids(vectors, basis, n):
    """Weight centroid over complex harmonics of each eigenvector (columns of ``vectors``)."""
    m = basis.size
    z = vectors[: m * n].reshape(m, n, -1)
    w0 = np.sum(np.abs(z[0]) ** 2, axis=0)
    c, s = z[1::2], z[2::2]
    w_plus = np.sum(np.abs(c - 1j * s) ** 2, axis=1) / 4
    w_minus = np.sum(np.abs(c + 1j * s) ** 2, axis=1) / 4
    k = np.arange(1, basis.harmonics + 1)[:, None]
    total = w0 + w_plus.sum(0) + w_minus.sum(0)
    return (k * (w_plus - w_minus)).sum(0) / total


def _select(eigenvalues, centroid, count, omega, tol=1e-3):
    """``count`` eigenvalues of smallest score, one per class lambda + i j Omega.

    The score is |centroid| + 0.05 min(|Im lambda| / Omega, 1): the centroid decides, and
    only near-ties (an eigenvector truncated at H can look centred although its class is
    resolved elsewhere) go to the eigenvalue in the fundamental strip.  Copies (same real
    part, imaginary parts j Omega apart, within ``tol`` Omega) of a taken class are skipped.
    """
    chosen = []
    score = np.abs(centroid) + 0.05 * np.minimum(np.abs(eigenvalues.imag) / omega, 1.0)
    for i in np.argsort(score, kind="stable"):
        lam = eigenvalues[i]
        taken = eigenvalues[chosen]
        shift = (lam.imag - taken.imag) / omega
        copy = ((np.abs(lam.real - taken.real) <= tol * omega) & (np.abs(shift - np.round(shift)) <= tol)
                & (np.round(shift) != 0))
        if not copy.any():
            chosen.append(i)
            if len(chosen) == count:
                break
    return eigenvalues[np.array(chosen, dtype=int)]


def _operators(balance, omega, damped, state=None):
    """Delta_1 and Delta_2 of the balance (sparse when the model is); ``state`` = (x, U) for rate terms."""
    d1 = 2 * omega * balance._nabla_mass
    if damped:
        d1 = d1 + balance._damping_blocks
    d2 = balance._mass_blocks
    if balance.rates:
        x, voltage = state
        _, jv, ja = balance._force_jacobians(x, omega, voltage, damped)
        blocks = balance.toeplitz_blocks(jv)
        if ja is not None:
            d2 = d2 + balance.pattern_matrix(balance.toeplitz_blocks(ja))
            rate = balance.basis.synthesis @ balance.basis.derivative
            blocks = blocks + 2 * omega * balance.toeplitz_blocks(ja, rate)
        d1 = d1 + balance.pattern_matrix(blocks)
    return d1, d2


def _dense_spectrum(balance, jacobian, omega, damped, state=None):
    size, n, m = balance.size, balance.n, balance.basis.size
    d1, d2 = _operators(balance, omega, damped, state)
    a = np.zeros((2 * size, 2 * size))
    a[:size, size:] = np.eye(size)
    if balance.rates >= 2:                   # Delta_2 is periodic: invert it whole
        a[size:, :size] = -np.linalg.solve(_dense(d2), _dense(jacobian))
        a[size:, size:] = -np.linalg.solve(_dense(d2), _dense(d1))
        return np.linalg.eig(a)
    minv = np.linalg.inv(_dense(balance.mass))
    a[size:, :size] = -np.einsum("ij,ajbk->aibk", minv, _dense(jacobian).reshape(m, n, m, n)).reshape(size, size)
    a[size:, size:] = -np.einsum("ij,ajbk->aibk", minv, _dense(d1).reshape(m, n, m, n)).reshape(size, size)
    return np.linalg.eig(a)


def _damping_and_mass(balance, omega, damped, state):
    """(c, d) -> Delta_1 c + Delta_2 d, from the n x n matrices when the model has no rate terms."""
    if balance.rates:
        d1, d2 = _operators(balance, omega, damped, state)
        return lambda c, d: np.asarray(d1 @ c + d2 @ d, dtype=float).ravel()
    m, n = balance.basis.size, balance.n
    M = balance.mass
    D = balance._damping if damped else None
    nabla = 2 * omega * balance.basis.derivative

    def apply(c, d):
        C, Dd = c.reshape(m, n), d.reshape(m, n)
        inner = nabla @ C + Dd
        out = (M @ inner.T).T
        if D is not None:
            out = out + (D @ C.T).T
        return np.asarray(out).ravel()
    return apply


def _partial_spectrum(balance, jacobian, omega, damped, count, state=None):
    """Eigenvalues nearest zero, at least all with |lambda| < Omega, and the sign of det dR/dx.

    Shift-invert Arnoldi at 0 from one LU of dR/dx: with w = (z, lambda z) the pencil is
    A w = lambda B w, A = [[0, I], [-J, -Delta_1]], B = diag(I, Delta_2), and
    A^-1 B (c, d) = (-J^-1 (Delta_1 c + Delta_2 d), c) has the eigenvalues 1 / lambda.  The
    count doubles until the farthest computed eigenvalue reaches |lambda| >= Omega, so that every
    exponent within the disk |lambda| < Omega is among them (its centred copy has |Im| <= Omega / 2).
    Returns None when that takes more than MAX_NEAREST eigenvalues.
    """
    from scipy.sparse.linalg import LinearOperator, eigs

    from .linalg import factor
    radius = omega
    size = balance.size
    lu = factor(jacobian)
    pencil = _damping_and_mass(balance, omega, damped, state)

    def apply(w):
        w = np.asarray(w).ravel()
        c, d = w[:size], w[size:]
        return np.concatenate([-lu.solve(pencil(c, d)), c])

    op = LinearOperator((2 * size, 2 * size), matvec=apply, dtype=float)
    k = count
    while k <= MAX_NEAREST and k < 2 * size - 2:
        inverse, vectors = eigs(op, k=k, which="LM")
        values = 1.0 / inverse
        if np.abs(values).max() >= radius:
            return values, vectors, lu.sign()
        k *= 2
    return None


def _mass_sign(balance, omega, damped, state):
    """Sign of det Delta_2 (+1 without acceleration terms: I (x) M is positive definite)."""
    if balance.rates < 2:
        return 1.0
    from .linalg import det_sign
    return det_sign(_operators(balance, omega, damped, state)[1])


def _positive_real(values):
    return int(np.count_nonzero((values.imag == 0) & (values.real > 0)))


@keyword_arguments(positional=2)
def floquet_exponents(balance, jacobian, *, omega, damped=True, x=None, voltage=0.0, dense_limit=None,
                      nearest=NEAREST):
    """The Floquet exponents (rad/s) of the state whose balance Jacobian is ``jacobian``.

    Parameters
    ----------
    balance : Balance
    jacobian : ndarray or sparse, shape (size, size)
        dR/dx at the state.
    omega : float
        Omega, rad/s (keyword-only, like every argument after ``jacobian``).
    damped : bool
        Include the model's damping (False for the free, undamped problem).
    x : ndarray, shape (size,), optional
        The state's coefficients; required when the model has rate terms (``rates`` >= 1),
        whose Jacobians enter the effective mass and damping.
    voltage : float
        The state's voltage amplitude U, V (used with ``x``).
    dense_limit : int, optional
        Up to this Hill-matrix size 2 n (2H+1) (default :data:`DENSE_LIMIT`) all eigenvalues
        are computed (dense); above it the eigenvalues closest to zero (shift-invert Arnoldi
        from one LU of dR/dx): ``nearest`` of them, doubled until they reach |lambda| >= Omega,
        so that every exponent with a copy in that disk (|Re lambda| < 0.86 Omega) is seen; of
        them those whose eigenvectors are centred (|centroid| <= 1/2) are kept.  The sign of
        det dR/dx (= the parity of the real positive eigenvalues of the whole pencil) checks
        the partial set: an odd number of real positive exponents outside the disk changes
        that parity, and the full spectrum is computed instead; so it is when a computed
        eigenvalue grows but no centred one does.  An even number of fast real exponents
        (strain localisation) is not seen by one state alone: the continued paths track it
        from point to point (see :class:`HillInfo`).

    Returns
    -------
    ndarray of complex, shape (2n,)
        Sorted by descending real part; NaN-padded when only part of the spectrum was computed.
    """
    return hill_spectrum(balance, jacobian, omega=omega, damped=damped, x=x, voltage=voltage, dense_limit=dense_limit,
                         nearest=nearest)[0]


@dataclass(frozen=True)
class HillInfo:
    """How :func:`hill_spectrum` found the exponents.

    Attributes
    ----------
    partial : bool
        Only the eigenvalues nearest zero were computed.
    det_sign : float
        Sign of det dR/dx (the parity of the real positive eigenvalues: -1 odd); NaN when
        the full spectrum was computed without it.
    """

    partial: bool
    det_sign: float


@keyword_arguments(positional=2)
def hill_spectrum(balance, jacobian, *, omega, damped=True, x=None, voltage=0.0, dense_limit=None,
                  nearest=NEAREST, full=False):
    """(exponents, :class:`HillInfo`): :func:`floquet_exponents` and how they were found.

    ``full`` forces the whole spectrum.
    """
    n = balance.n
    dense_limit = DENSE_LIMIT if dense_limit is None else dense_limit
    state = None
    if balance.rates:
        if x is None:
            raise ParameterError("x", "floquet_exponents: the model has rate terms; pass the state x=")
        state = (np.asarray(x, dtype=float), float(voltage))
    partial, det_j = None, math.nan
    if 2 * balance.size > dense_limit and not full:
        from scipy.sparse.linalg import ArpackError, ArpackNoConvergence
        try:
            partial = _partial_spectrum(balance, jacobian, omega, damped, nearest, state)
        except (ArpackError, ArpackNoConvergence, RuntimeError, np.linalg.LinAlgError):
            partial = None
        if partial is not None:
            # det dR/dx = det Delta_2 prod(-lambda_i) over the whole pencil: its sign is the parity of
            # the real positive eigenvalues; one the partial spectrum does not see forces the full one
            values, vectors, det_j = partial
            if det_j * _mass_sign(balance, omega, damped, state) != (-1.0) ** _positive_real(values):
                partial = None
    if partial is not None:
        centroid = _centroids(vectors, balance.basis, n)
        centred = np.abs(centroid) <= 0.5      # a partial spectrum may lack a class's centred copy
        growing = values.real > GROWTH_TOLERANCE * omega
        if growing.any() and not growing[centred].any():
            partial = None                       # a copy grows whose centred exponent is outside the disk
        else:
            values, centroid = values[centred], centroid[centred]
    if partial is None:
        values, vectors = _dense_spectrum(balance, jacobian, omega, damped, state)
        centroid = _centroids(vectors, balance.basis, n)
    lam = _select(values, centroid, 2 * n, omega)
    lam = lam[np.argsort(-lam.real, kind="stable")]
    exps = np.concatenate([lam, np.full(2 * n - lam.size, np.nan + 0j)])
    return exps, HillInfo(partial=partial is not None, det_sign=float(det_j))


@keyword_arguments()
def multipliers(exponents, *, omega):
    """Floquet multipliers exp(lambda T), T = 2 pi / Omega."""
    return np.exp(np.asarray(exponents) * 2 * np.pi / omega)
