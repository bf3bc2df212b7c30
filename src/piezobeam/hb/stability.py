"""Stability of single-harmonic steady states from the averaged (slow-flow) equations.

Write p = a(t) cos(Omega t) + b(t) sin(Omega t) with the variation-of-parameters constraint
a' cos + b' sin = 0, substitute into eq. (26) and average over one period.  To first order
the slow flow is

    B z' = -R(z),   z = (a, b),   B = 2 m Omega [[0, 1], [-1, 0]],

with R the balance residual (:func:`~piezobeam.hb.balance.balance_residual`).  Its Jacobian
at a steady state is J = -B^{-1} dR/dz, with

    trace J = -d / m,     det J = det(dR/dz) / (2 m Omega)^2.

The trace is negative for any damping, so a steady state is asymptotically stable exactly
when det(dR/dz) > 0; det(dR/dz) = 0 is the vertical tangent of the frequency response
(saddle-node bifurcation, the jump points).  Instabilities that single-harmonic averaging
cannot see (e.g. secondary or parametric resonances) need a Floquet analysis.
"""

from __future__ import annotations

import numpy as np

from .._frequency import keyword_arguments
from .balance import balance_terms, damping_slope, phase_of, residual_jacobian_entries

__all__ = ["residual_jacobian", "slow_flow_jacobian", "is_stable", "stable_at"]


def _entries(osc, *, omega, voltage, a, b):
    omega, voltage, a, b = (np.asarray(v, float) for v in (omega, voltage, a, b))
    k, D, _, G = balance_terms(osc, omega=omega, voltage=voltage)
    return residual_jacobian_entries(k, D, G, osc.eps1, a, b, damping_slope(osc, omega=omega))


@keyword_arguments()
def residual_jacobian(osc, *, omega, voltage, a, b):
    """dR/dz of the balance residual at z = (a, b).

    Parameters
    ----------
    osc : SingleModeOscillator
    omega, voltage, a, b : array_like, broadcastable
        Omega (rad/s), U0 (V) and the cos/sin amplitudes of p.

    Returns
    -------
    ndarray, shape (..., 2, 2)
    """
    j11, j12, j21, j22 = np.broadcast_arrays(*_entries(osc, omega=omega, voltage=voltage, a=a, b=b))
    return np.stack([np.stack([j11, j12], -1), np.stack([j21, j22], -1)], -2)


@keyword_arguments()
def slow_flow_jacobian(osc, *, omega, voltage, a, b):
    """J = -B^{-1} dR/dz of the averaged equations B z' = -R(z).

    Returns
    -------
    ndarray, shape (..., 2, 2)
        Eigenvalues (rad/s) with negative real parts mean an asymptotically stable state.
    """
    jr = residual_jacobian(osc, omega=omega, voltage=voltage, a=a, b=b)
    w2 = 2 * osc.m * np.broadcast_to(np.asarray(omega, float), jr.shape[:-2])
    with np.errstate(divide="ignore", invalid="ignore"):
        row_a = jr[..., 1, :] / w2[..., None]   # a' = +R_s / (2 m Omega)
        row_b = -jr[..., 0, :] / w2[..., None]  # b' = -R_c / (2 m Omega)
    return np.stack([row_a, row_b], -2)


@keyword_arguments()
def is_stable(osc, *, omega, voltage, a, b):
    """True where the slow flow is stable at z = (a, b); False at NaN.

    Stable means det(dR/dz) > 0 (trace J = -d/m <= 0).  For an undamped oscillator
    (d = 0) this marks the centres of the conservative slow flow.

    Returns
    -------
    ndarray of bool
    """
    j11, j12, j21, j22 = _entries(osc, omega=omega, voltage=voltage, a=a, b=b)
    with np.errstate(invalid="ignore"):
        return np.asarray(j11 * j22 - j12 * j21 > 0)


@keyword_arguments()
def stable_at(osc, *, omega, voltage, amplitude):
    """Whether the steady state of amplitude A at (Omega, U0) is stable; False where Omega or
    U0 is not finite (a point of an amplitude-parametrised curve that does not exist).

    The state's phase follows from the balance (:func:`~piezobeam.hb.balance.phase_of`),
    then :func:`is_stable` decides.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega, voltage, amplitude : array_like, keyword, broadcastable
        Omega (rad/s), U0 (V) and A (units of p).

    Returns
    -------
    ndarray of bool
    """
    A = np.asarray(amplitude, float)
    phase = phase_of(osc, omega=np.nan_to_num(omega), voltage=np.nan_to_num(voltage), amplitude=A)
    stable = is_stable(osc, omega=omega, voltage=voltage, a=A * np.cos(phase), b=A * np.sin(phase))
    return stable & np.isfinite(omega) & np.isfinite(voltage)
