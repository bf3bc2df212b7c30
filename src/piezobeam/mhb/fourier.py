"""Real Fourier basis of harmonics 0..H and the sampling of the alternating frequency-time method.

A periodic q(tau), tau = Omega t, is stored as the rows of a (2H+1, n) array

    Q[0] = constant,  Q[2k-1] = cos(k tau) coefficient,  Q[2k] = sin(k tau) coefficient,

and flattened row-major, so coefficient (row a, coordinate i) is entry a n + i.
N equidistant samples project products exactly when no harmonic of degree <= d H aliases onto
0..H, i.e. N >= (d + 1) H + 1 for a polynomial force of degree d.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.fft import next_fast_len

from ..errors import ParameterError

__all__ = ["FourierBasis", "fourier_basis", "sample_count", "period_phasors"]


def period_phasors(samples, axis: int = 0) -> np.ndarray:
    """Complex amplitudes c_h (h = 0 .. N/2) with w = sum_h Re(c_h e^{i h tau}) from one period
    of N equally spaced samples along ``axis`` (tau_j = 2 pi j / N, the end point left out).

    The one place a sampled period becomes harmonics: c_0 is the mean, and for h >= 1,
    c_h = C_h - i S_h of the rows (cos, sin) of the layout above.
    """
    samples = np.asarray(samples)
    c = np.fft.rfft(samples, axis=axis) / samples.shape[axis]
    np.moveaxis(c, axis, 0)[1:] *= 2.0
    return c


def sample_count(harmonics: int, degree: int) -> int:
    """Smallest FFT-friendly N >= (degree + 1) H + 1 (exact AFT for polynomials of that degree)."""
    return next_fast_len((max(int(degree), 1) + 1) * int(harmonics) + 1)


@dataclass(frozen=True, eq=False)
class FourierBasis:
    """Synthesis and analysis matrices of one (H, N) pair (read-only, cached).

    Attributes
    ----------
    harmonics : int
        H.
    tau : ndarray, shape (N,)
        Sample phases 2 pi j / N.
    synthesis : ndarray, shape (N, 2H+1)
        q(tau_j) = synthesis @ Q.
    analysis : ndarray, shape (2H+1, N)
        Q = analysis @ q(tau_j) (exact inverse of synthesis on harmonics 0..H).
    order : ndarray, shape (2H+1,)
        Harmonic number k of each row.
    derivative : ndarray, shape (2H+1, 2H+1)
        d/dtau in coefficient space: rows of d Q / d tau = derivative @ Q.
    cos_tau : ndarray, shape (N,)
        cos(tau_j), the voltage shape.
    """

    harmonics: int
    tau: np.ndarray
    synthesis: np.ndarray
    analysis: np.ndarray
    order: np.ndarray
    derivative: np.ndarray
    cos_tau: np.ndarray

    @property
    def size(self) -> int:
        return 2 * self.harmonics + 1

    @property
    def samples(self) -> int:
        return self.tau.size


def _orders(H):
    order = np.zeros(2 * H + 1, dtype=int)
    order[1::2] = order[2::2] = np.arange(1, H + 1)
    return order


def _derivative(H):
    d = np.zeros((2 * H + 1, 2 * H + 1))
    k = np.arange(1, H + 1)
    d[2 * k - 1, 2 * k] = k      # cos row of q' takes k * sin coefficient
    d[2 * k, 2 * k - 1] = -k     # sin row takes -k * cos coefficient
    return d


@lru_cache(maxsize=64)
def fourier_basis(harmonics: int, samples: int) -> FourierBasis:
    """The cached :class:`FourierBasis` of H harmonics sampled at N points (N >= 2H + 1)."""
    H, N = int(harmonics), int(samples)
    if H < 0 or N < 2 * H + 1:
        raise ParameterError("samples", f"need H >= 0 and N >= 2H + 1, got H = {H}, N = {N}")
    tau = 2 * np.pi * np.arange(N) / N
    order = _orders(H)
    phase = np.outer(tau, order)
    synth = np.where(np.arange(2 * H + 1) % 2 == 1, np.cos(phase), np.sin(phase))
    synth[:, 0] = 1.0
    weight = np.full(2 * H + 1, 2.0 / N)
    weight[0] = 1.0 / N
    analysis = synth.T * weight[:, None]
    arrays = [tau, synth, analysis, order, _derivative(H), np.cos(tau)]
    for a in arrays:
        a.setflags(write=False)
    return FourierBasis(H, *arrays)
