"""Small hand-made reduced models: the single-mode equation (26) and a beam-like n-mode model.

They exercise the integrator without a modal analysis (tests, benchmarks, docs).  The
output point of these models is arbitrary: their ``shape_values`` ignore x and return
the constant shape values ``phi``.
"""

from __future__ import annotations

import numpy as np

from ..rom import ReducedModel

__all__ = ["single_mode", "beam_like"]


def _constant_shapes(phi: np.ndarray):
    phi = np.asarray(phi, dtype=float).reshape(-1, 1)

    def shape_values(x, derivative=0):
        return np.repeat(phi if derivative == 0 else np.zeros_like(phi), np.size(x), axis=1)

    return shape_values


def single_mode(m: float = 1.0, d: float = 0.0, c: float = 1.0, f: float = 1.0, eps1: float = 0.0,
                q: float = 0.0, h: float = 0.0, g: float = 0.0, phi: float = 1.0,
                label: str = "single mode") -> ReducedModel:
    """m p'' + d p' + c p + q p^2 + eps1 p^3 = (f + h p + g p^2) U(t), eq. (26); w = phi p.

    Examples
    --------
    >>> duffing = single_mode(d=0.1, eps1=0.1)
    >>> duffing.cubic.shape
    (1, 1, 1, 1)
    """
    one = np.ones((1, 1))
    return ReducedModel(
        mass=m * one, damping=d * one, stiffness=c * one, forcing=np.array([f]),
        quadratic=q * np.ones((1, 1, 1)), cubic=eps1 * np.ones((1, 1, 1, 1)),
        parametric_linear=h * one, parametric_quadratic=g * np.ones((1, 1, 1)),
        shape_values=_constant_shapes(np.array([phi])), label=label)


def beam_like(n: int = 4, f1: float = 15.58, eps1: float = -3.8e9, alpha: float = 0.15,
              beta: float = 3.165e-6, forcing: float = 8.8e-5, seed: int = 0) -> ReducedModel:
    """An n-mode model of the magnitude of the paper's cantilever (mass-normalised modes).

    Natural frequencies f1 (beta_k L / beta_1 L)^2 of a uniform clamped-free beam,
    Rayleigh damping D = alpha M + beta K (eq. 28), modal forcing of alternating sign,
    output shape values of magnitude 4 (m / (kg^0.5 m)), and a fully symmetric softening
    cubic tensor K3 whose diagonal entry (0, 0, 0, 0) is ``eps1``; the remaining entries
    are random with the same scale times the product of the mode orders.  Symmetric
    layout: K2 = G1 = G2 = 0.
    """
    roots = np.array([1.875104069, 4.694091133, 7.854757438, 10.99554073])
    extra = (np.arange(len(roots), n) + 0.5) * np.pi
    beta_l = np.concatenate([roots, extra])[:n]
    omega = 2 * np.pi * f1 * (beta_l / beta_l[0]) ** 2
    k = np.diag(omega**2)
    rng = np.random.default_rng(seed)
    scale = np.outer(np.arange(1, n + 1), np.arange(1, n + 1))
    raw = rng.uniform(0.2, 1.0, (n, n, n, n)) * np.einsum("ij,kl->ijkl", scale, scale) / 4.0
    k3 = np.zeros_like(raw)
    for p in _permutations4():
        k3 += raw.transpose(p)
    k3 /= 24.0
    k3 *= eps1 / k3[0, 0, 0, 0]
    sign = (-1.0) ** np.arange(n)
    return ReducedModel(
        mass=np.eye(n), damping=alpha * np.eye(n) + beta * k, stiffness=k,
        forcing=forcing * sign * np.arange(1, n + 1), quadratic=np.zeros((n, n, n)), cubic=k3,
        parametric_linear=np.zeros((n, n)), parametric_quadratic=np.zeros((n, n, n)),
        shape_values=_constant_shapes(4.0 * sign), label=f"beam-like synthetic model, {n} modes")


def _permutations4():
    import itertools

    return list(itertools.permutations(range(4)))
