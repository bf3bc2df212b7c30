"""What a user reads off a periodic state: harmonic magnitudes, the peak, the highest harmonic's share."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["harmonic_phasors", "harmonic_magnitudes", "peak_values", "highest_share"]


def harmonic_phasors(coef):
    """X_k for k = 0..H of scalar signals, w = X_0 + sum Re(X_k e^{i k tau}): X_0 the mean and
    X_k = C_k - i S_k of the rows (cos, sin); coef (P, 2H+1) or (2H+1,) -> (P, H+1) or (H+1,)."""
    coef = np.asarray(coef, dtype=float)
    return np.concatenate([coef[..., :1], coef[..., 1::2] - 1j * coef[..., 2::2]], axis=-1)


def harmonic_magnitudes(coef):
    """|harmonic k| for k = 0..H of scalar signals, coef (P, 2H+1) -> (P, H+1)."""
    coef = np.asarray(coef)
    return np.column_stack([np.abs(coef[:, 0]), np.hypot(coef[:, 1::2], coef[:, 2::2])])


def _series(coef, tau, derivative):
    k = np.arange(1, (coef.shape[1] - 1) // 2 + 1)
    c, s = coef[:, 1::2], coef[:, 2::2]
    ph = tau[..., None] * k
    cos, sin = np.cos(ph), np.sin(ph)
    if derivative == 0:
        return coef[:, :1] + np.sum(c[:, None] * cos + s[:, None] * sin, axis=-1)
    kd = k ** derivative
    if derivative == 1:
        return np.sum(kd * (s[:, None] * cos - c[:, None] * sin), axis=-1)
    return -np.sum(kd * (c[:, None] * cos + s[:, None] * sin), axis=-1)


@lru_cache(maxsize=32)
def _grid(H, samples):
    """(phases, synthesis (samples, 2H+1)) of an equidistant grid, read-only."""
    grid = 2 * np.pi * np.arange(samples) / samples
    k = np.arange(1, H + 1)
    synth = np.empty((samples, 2 * H + 1))
    synth[:, 0] = 1.0
    synth[:, 1::2] = np.cos(np.outer(grid, k))
    synth[:, 2::2] = np.sin(np.outer(grid, k))
    for a in (grid, synth):
        a.setflags(write=False)
    return grid, synth


def peak_values(coef, oversample=16):
    """max over tau of |signal(tau)|, coef (P, 2H+1) -> (P,), refined to round-off by Newton."""
    coef = np.asarray(coef, dtype=float)
    if coef.shape[0] == 0:
        return np.zeros(0)
    H = (coef.shape[1] - 1) // 2
    grid, synth = _grid(H, oversample * (2 * H + 1))
    values = coef @ synth.T
    tau = grid[np.argmax(np.abs(values), axis=1)][:, None]
    for _ in range(4):
        d1, d2 = _series(coef, tau, 1), _series(coef, tau, 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(d2 != 0, d1 / d2, 0.0)
        tau = tau - np.clip(step, -np.pi / (oversample * (2 * H + 1)), np.pi / (oversample * (2 * H + 1)))
    refined = np.abs(_series(coef, tau, 0)[:, 0])
    return np.maximum(refined, np.abs(values).max(axis=1))


def highest_share(coefficients, mass):
    """RMS share of harmonic H in q, mass-weighted: sqrt(E_H / sum_k E_k), shape (P,).

    coefficients (P, 2H+1, n); E_0 = Q0^T M Q0, E_k = (Qc^T M Qc + Qs^T M Qs) / 2.
    """
    Q = np.asarray(coefficients)
    P, m, n = Q.shape
    flat = Q.reshape(P * m, n)
    energy = np.einsum("ij,ij->i", flat, np.asarray(mass @ flat.T).T).reshape(P, m)
    energy[:, 1:] *= 0.5
    per_harmonic = np.column_stack([energy[:, 0], energy[:, 1::2] + energy[:, 2::2]])
    total = per_harmonic.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, np.sqrt(np.abs(per_harmonic[:, -1]) / total), 0.0)
