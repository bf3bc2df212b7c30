"""First-harmonic balance of eq. (26) and the amplitude polynomial (31).

With p = A cos(Omega t - phi) = a cos(Omega t) + b sin(Omega t) (a = A cos phi, b = A sin phi)
and U = U0 cos(Omega t), the cos- and sin-components of eq. (26) are

    R_c = k a + D b + 3/4 eps1 (a^2 + b^2) a - F - G (3 a^2 + b^2) / 4 = 0
    R_s = k b - D a + 3/4 eps1 (a^2 + b^2) b - G a b / 2          = 0

with k = c - m Omega^2, D = d Omega, F = f U0, G = g U0.  q p^2 and h p U only produce a
constant and a second harmonic, so they do not enter.  Rotated onto the response phase:

    K A = P cos(phi),   D A = Q sin(phi),
    K = k + 3/4 eps1 A^2,   P = F + 3/4 G A^2,   Q = F + 1/4 G A^2.

Eliminating phi gives, with X = A^2, X (K^2 Q^2 + D^2 P^2) - P^2 Q^2 = 0: the degree-5
polynomial (31), sum_i a_i X^i, whose coefficients are :func:`balance_polynomial`
(docs/harmonic-balance.md derives them; the printed eq. (32) is :func:`paper_eq32_coefficients`).

Non-linear damping mu2 p^2 p' + mu3 p'^3 (docs/damping.md) has the first harmonic
(mu2 / 4 + 3/4 mu3 Omega^2) X p': D becomes D + E X with E = :func:`damping_slope`, and the
polynomial stays of degree 5.  Electrostriction fe U^2 gives only a mean and 2 Omega.
"""

from __future__ import annotations

import numpy as np

from .._frequency import keyword_arguments
from ..system.material import first_harmonic_damping

__all__ = ["balance_terms", "damping_law", "damping_slope", "amplitude_terms", "amplitude_slopes", "curve_function",
           "damping_of",
           "balance_residual", "residual_jacobian_entries", "balance_polynomial",
           "paper_eq32_coefficients", "phase_of"]


def balance_terms(osc, *, omega, voltage):
    """The four scalars of the balance, k, D, F, G, broadcast over omega and voltage.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega : array_like, keyword
        Omega, rad/s.
    voltage : array_like, keyword
        U0, V.

    Returns
    -------
    k, D, F, G : ndarray, broadcast shape
        k = c - m Omega^2, D = d Omega, F = f U0, G = g U0.
    """
    omega, voltage = np.broadcast_arrays(np.asarray(omega, float), np.asarray(voltage, float))
    return (osc.c - osc.m * omega**2, osc.d * omega, osc.f * voltage, osc.g * voltage)


def damping_law(osc):
    """(mu2 / 4, 3/4 mu3): the first harmonic of mu2 p^2 p' + mu3 p'^3 under p = A cos(Omega t
    - phi) is X (mu2 / 4 + 3/4 mu3 Omega^2) p' at X = A^2 (docs/damping.md), so the equivalent
    damping is d_eq = d + X (a + b Omega^2) with (a, b) these two numbers.

    The law itself is :func:`piezobeam.system.material.first_harmonic_damping`;
    :func:`damping_slope`, :func:`damping_of`,
    :meth:`SingleModeOscillator.damping_at <piezobeam.hb.SingleModeOscillator.damping_at>` and
    the fold and top equations read it.  Attributes absent: 0; plain arithmetic, so a namespace
    of complex coefficients (complex steps) goes through.
    """
    return first_harmonic_damping(getattr(osc, "mu2", 0.0), getattr(osc, "mu3", 0.0))


def damping_slope(osc, *, omega):
    """E = Omega (mu2 / 4 + 3/4 mu3 Omega^2): the balance's D + E X of non-linear damping.

    Oscillators (or namespaces) without mu2 and mu3 give 0.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega : array_like, keyword
        Omega, rad/s.

    Returns
    -------
    ndarray or float
        E, units of D per unit X.
    """
    a, b = damping_law(osc)
    omega = np.asarray(omega, float) if not np.iscomplexobj(omega) else omega
    return omega * (a + b * omega * omega)


def amplitude_terms(osc, X):
    """P, Q per volt and kappa of the rotated balance at X = A^2 (module docstring).

    P / U0 = f + 3/4 g X,  Q / U0 = f + 1/4 g X,  kappa = c + 3/4 eps1 X  (so K = kappa - m Omega^2).
    Only the attributes c, eps1, f, g of ``osc`` are read, and the arithmetic is plain, so a
    namespace of complex coefficients (complex-step derivatives) goes through.

    Parameters
    ----------
    osc : SingleModeOscillator
    X : array_like
        A^2, (units of p)^2.

    Returns
    -------
    P, Q, kappa : ndarray, shape of X
        P and Q in units of force per volt; multiply by U0 for eq. (31)'s P and Q.
    """
    return osc.f + 0.75 * osc.g * X, osc.f + 0.25 * osc.g * X, osc.c + 0.75 * osc.eps1 * X


def amplitude_slopes(osc):
    """dP/dX, dQ/dX (per volt) and dkappa/dX of :func:`amplitude_terms`: 3/4 g, 1/4 g, 3/4 eps1."""
    return 0.75 * osc.g, 0.25 * osc.g, 0.75 * osc.eps1


def damping_of(osc, X, *, omega_squared):
    """d_eq = d + X (mu2 / 4 + 3/4 mu3 w) at X = A^2, w = Omega^2 (``omega_squared``, (rad/s)^2)
    and its slope dd_eq/dX.

    The first-harmonic damping of the non-linear damping (docs/damping.md); plain arithmetic
    on the attributes d, mu2, mu3 (absent: 0), so complex steps go through.
    """
    a, b = damping_law(osc)
    slope = a + b * omega_squared
    return osc.d + X * slope, slope


def curve_function(osc, voltage, X, *, omega_squared):
    """F(w, X) = X Q^2 (kappa - m w)^2 + d^2 w X P^2 - P^2 Q^2, zero on a steady state.

    Eq. (31) with w = Omega^2 and P, Q, kappa of :func:`amplitude_terms` (P, Q times U0);
    the same as X (K^2 Q^2 + D^2 P^2) - P^2 Q^2 of the module docstring.  Plain arithmetic
    on the attributes m, d, c, eps1, f, g, so complex steps go through.

    Parameters
    ----------
    osc : SingleModeOscillator
    voltage, X : array_like, broadcastable
        U0 (V) and A^2 ((units of p)^2).
    omega_squared : array_like, keyword, broadcastable
        w = Omega^2, (rad/s)^2.
    """
    w = omega_squared
    P, Q, kappa = amplitude_terms(osc, X)
    P, Q = voltage * P, voltage * Q
    d, _ = damping_of(osc, X, omega_squared=w)
    return X * Q**2 * (kappa - osc.m * w) ** 2 + d**2 * w * X * P**2 - P**2 * Q**2


@keyword_arguments()
def balance_residual(osc, *, omega, voltage, a, b):
    """Cos- and sin-components (R_c, R_s) of eq. (26) for p = a cos(Omega t) + b sin(Omega t).

    Returns
    -------
    ndarray, shape (..., 2)
        Zero at a single-harmonic steady state.
    """
    k, D, F, G = balance_terms(osc, omega=omega, voltage=voltage)
    E = damping_slope(osc, omega=omega)
    rc, rs = residual_components(k, D, F, G, osc.eps1, np.asarray(a, float), np.asarray(b, float), E)
    return np.stack(np.broadcast_arrays(rc, rs), axis=-1)


def residual_components(k, D, F, G, eps1, a, b, E=0.0):
    """(R_c, R_s) of the module docstring from the balance scalars; plain arithmetic, so it
    takes floats as well as arrays (the slow flow calls it once per time step).  ``E`` is
    the non-linear damping's :func:`damping_slope` (D becomes D + E (a^2 + b^2))."""
    X = a * a + b * b
    cubic = 0.75 * eps1 * X
    Dx = D + E * X
    rc = k * a + Dx * b + cubic * a - F - 0.25 * G * (3 * a * a + b * b)
    rs = k * b - Dx * a + cubic * b - 0.5 * G * a * b
    return rc, rs


def residual_jacobian_entries(k, D, G, eps1, a, b, E=0.0):
    """d(R_c, R_s)/d(a, b) of :func:`residual_components`: (dR_c/da, dR_c/db, dR_s/da, dR_s/db)."""
    e = 0.75 * eps1
    X = a * a + b * b
    return (k + e * (3 * a * a + b * b) - 1.5 * G * a + 2 * E * a * b,
            D + 2 * e * a * b - 0.5 * G * b + E * (X + 2 * b * b),
            -D + 2 * e * a * b - 0.5 * G * b - E * (X + 2 * a * a),
            k + e * (a * a + 3 * b * b) - 0.5 * G * a - 2 * E * a * b)


@keyword_arguments()
def balance_polynomial(osc, *, omega, voltage):
    """Coefficients a_0 .. a_5 of the amplitude polynomial (31) in X = A^2.

    Expanding X (K^2 Q^2 + D^2 P^2) - P^2 Q^2 (module docstring):

    - a_0 = -F^4
    - a_1 = F^2 (k^2 + D^2) - 2 F^3 G
    - a_2 = 3/2 F^2 eps1 k - 11/8 F^2 G^2 + 1/2 F G (k^2 + 3 D^2)
    - a_3 = 9/16 eps1^2 F^2 + 1/16 G^2 (k^2 + 9 D^2) + 3/4 eps1 k F G - 3/8 F G^3
    - a_4 = 9/32 eps1^2 F G + 3/32 eps1 k G^2 - 9/256 G^4
    - a_5 = 9/256 eps1^2 G^2

    Non-linear damping (D + E X, :func:`damping_slope`) adds 2 D E F^2 to a_2,
    3 D E F G + E^2 F^2 to a_3, 9/8 D E G^2 + 3/2 E^2 F G to a_4 and 9/16 E^2 G^2 to a_5.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega, voltage : array_like, broadcastable
        Omega in rad/s and U0 in V.

    Returns
    -------
    ndarray, shape (..., 6)
        a_i in ascending powers of X.
    """
    k, D, F, G = balance_terms(osc, omega=omega, voltage=voltage)
    E = damping_slope(osc, omega=omega)
    e = osc.eps1
    k2, D2, F2, G2 = k * k, D * D, F * F, G * G
    DE, E2 = D * E, E * E
    return np.stack([
        -F2 * F2,
        F2 * (k2 + D2) - 2 * F2 * F * G,
        1.5 * F2 * e * k - 1.375 * F2 * G2 + 0.5 * F * G * (k2 + 3 * D2) + 2 * DE * F2,
        0.5625 * e * e * F2 + 0.0625 * G2 * (k2 + 9 * D2) + 0.75 * e * k * F * G - 0.375 * F * G2 * G
        + 3 * DE * F * G + E2 * F2,
        0.28125 * e * e * F * G + 0.09375 * e * k * G2 - 0.03515625 * G2 * G2
        + 1.125 * DE * G2 + 1.5 * E2 * F * G,
        0.03515625 * e * e * G2 + 0.5625 * E2 * G2,
    ], axis=-1)


@keyword_arguments()
def paper_eq32_coefficients(osc, *, omega, voltage):
    """The coefficients a_0 .. a_5 of eq. (32) exactly as printed, for comparison only.

    The paper writes eq. (29) with F_0 = f U0 and eps_bar^(2) = -g U0.  a_1's F_0^3 term and
    a_3's first bracket disagree with the derivation (docs/harmonic-balance.md);
    use :func:`balance_polynomial` for computations.

    Returns
    -------
    ndarray, shape (..., 6)
    """
    k, D, F, G = balance_terms(osc, omega=omega, voltage=voltage)
    e, eb = osc.eps1, -G
    k2, D2, F2 = k * k, D * D, F * F
    return np.stack([
        -F2 * F2,
        (k2 + D2) * F2 - 0.5 * eb * F2 * F,
        (1.5 * k * e - 11 / 8 * eb**2) * F2 - 0.5 * (k2 + 3 * D2) * eb * F,
        (k / 16 + 9 * D2) * eb**2 + 9 / 16 * e * e * F2 - 0.75 * k * F * e * eb + 3 / 8 * F * eb**3,
        -9 / 32 * e * e * eb * F - 9 / 256 * eb**4 + 3 / 32 * k * e * eb**2,
        9 / 256 * e * e * eb**2,
    ], axis=-1)


@keyword_arguments()
def phase_of(osc, *, omega, voltage, amplitude):
    """The phase lag phi of p = A cos(Omega t - phi) on a root of the polynomial.

    From K A = P cos(phi) and D A = Q sin(phi).  Meaningful only where ``amplitude`` solves
    eq. (31); returns 0 where A = 0.

    Returns
    -------
    ndarray
        phi in (-pi, pi], rad.
    """
    omega, voltage = np.broadcast_arrays(np.asarray(omega, float), np.asarray(voltage, float))
    A = np.asarray(amplitude, float)
    P, Q, kappa = amplitude_terms(osc, A * A)
    K, D = kappa - osc.m * omega**2, osc.d * omega + damping_slope(osc, omega=omega) * A * A
    P, Q = voltage * P, voltage * Q
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_phi = np.where(P != 0, K * A / P, 0.0)
        sin_phi = np.where(Q != 0, D * A / Q, 0.0)
    return np.where(A > 0, np.arctan2(sin_phi, cos_phi), 0.0)
