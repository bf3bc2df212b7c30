"""The reduced-order (Ritz) model, eq. (25), as arrays.

    M p'' + D p' + K p + K2[p, p] + K3[p, p, p] + N[p, p, p''] + N[p, p', p'] = U(t) (F + G1 p + G2[p, p])

with ``K2[p, p]_k = sum_ij K2[k, i, j] p_i p_j`` and so on.  K2 comes from E_c^(1),
K3 from E_c^(2), F from gamma_0 (linear forcing), G1 from gamma_1 and G2 from gamma_2
(the voltage-dependent "parametric" terms).  N, the longitudinal inertia of the inextensible
beam (piezobeam.geometry), is absent (None) for the other beam theories:
N[p, p, p'']_m = sum N[m, i, k, l] p_i p_k p_l''.  With one shape function this is eq. (26):
m p'' + d p' + c p + q p^2 + eps1 p^3 = (f + h p + g p^2) U(t).

Two optional parts (zero unless the material table sets them): electrostriction adds
U(t)^2 F_E to the right side (docs/electrostriction.md), and the non-linear material damping
adds C2[p, p, p'] + C3[p', p', p'] to the left (docs/damping.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import cast

import numpy as np

__all__ = ["ReducedModel"]


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """Arrays of the n-mode model (SI: p in the units of the shape functions' amplitude).

    Attributes
    ----------
    mass, damping, stiffness : ndarray, shape (n, n)
    forcing : ndarray, shape (n,)
        F, N/V (generalised).
    quadratic : ndarray, shape (n, n, n)
        K2, symmetric in its last two indices.
    cubic : ndarray, shape (n, n, n, n)
        K3, symmetric in its last three indices.
    parametric_linear : ndarray, shape (n, n)
        G1.
    parametric_quadratic : ndarray, shape (n, n, n)
        G2, symmetric in its last two indices.
    shape_values : callable
        ``shape_values(x, derivative=0) -> ndarray, shape (n, len(x))``: the shape
        functions Phi_k (or a derivative) at points x, so that w(x) = shape_values(x).T @ p.
    strain_sampler : callable or None
        ``strain_sampler(p) -> ndarray, shape p.shape[:-1]``: the peak |S| in the
        piezoceramic for modal coordinates p (used by :meth:`peak_strain`).
    label : str
    forcing_quadratic : ndarray, shape (n,), default zeros
        F_E, N/V^2: electrostriction, the force U^2 F_E (``-int m_02 Phi''``).
    damping_displacement : ndarray, shape (n, n, n, n), default zeros
        C2 of the damping force C2[k, i, j, l] p_i p_j p'_l (``int c_2 Phi''^4``), N s / p^3.
    damping_rate : ndarray, shape (n, n, n, n), default zeros
        C3 of the damping force C3[k, i, j, l] p'_i p'_j p'_l (``int c_3 Phi''^4``).
    inertia : ndarray, shape (n, n, n, n), or None
        N of the longitudinal inertia force N[m, i, k, l] p_i (p_k p_l'' + p_k' p_l'), kg/m^2;
        None when the beam theory has none.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    forcing: np.ndarray
    quadratic: np.ndarray
    cubic: np.ndarray
    parametric_linear: np.ndarray
    parametric_quadratic: np.ndarray
    shape_values: Callable = field(repr=False)
    strain_sampler: Callable | None = field(default=None, repr=False)
    label: str = ""
    forcing_quadratic: np.ndarray | None = None
    damping_displacement: np.ndarray | None = None
    damping_rate: np.ndarray | None = None
    inertia: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        n = np.shape(self.mass)[0]
        for name, shape in (("forcing_quadratic", (n,)), ("damping_displacement", (n,) * 4),
                            ("damping_rate", (n,) * 4)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros(shape))

    @property
    def n(self) -> int:
        return self.mass.shape[0]

    @property
    def has_nonlinear_damping(self) -> bool:
        return bool(np.any(self.damping_displacement != 0) or np.any(self.damping_rate != 0))

    @property
    def has_electrostriction(self) -> bool:
        return bool(np.any(self.forcing_quadratic != 0))

    def damping_force(self, p, v):
        """C2[p, p, v] + C3[v, v, v], shape (n,) or (..., n): the non-linear damping force."""
        p, v = np.asarray(p, dtype=float), np.asarray(v, dtype=float)
        return (np.einsum("kijl,...i,...j,...l->...k", self.damping_displacement, p, p, v)
                + np.einsum("kijl,...i,...j,...l->...k", self.damping_rate, v, v, v))

    def restrict(self, modes) -> ReducedModel:
        """The model on a subset of its shape functions (indices ``modes``)."""
        idx = np.asarray(modes, dtype=int)
        ix2 = np.ix_(idx, idx)
        shape_values = self.shape_values

        def sub_shapes(x, derivative=0):
            return shape_values(x, derivative)[idx]

        # filled by __post_init__: arrays, never None
        forcing_quadratic = cast(np.ndarray, self.forcing_quadratic)
        damping_displacement = cast(np.ndarray, self.damping_displacement)
        damping_rate = cast(np.ndarray, self.damping_rate)
        return ReducedModel(
            mass=self.mass[ix2],
            damping=self.damping[ix2],
            stiffness=self.stiffness[ix2],
            forcing=self.forcing[idx],
            quadratic=self.quadratic[np.ix_(idx, idx, idx)],
            cubic=self.cubic[np.ix_(idx, idx, idx, idx)],
            parametric_linear=self.parametric_linear[ix2],
            parametric_quadratic=self.parametric_quadratic[np.ix_(idx, idx, idx)],
            shape_values=sub_shapes,
            strain_sampler=None if self.strain_sampler is None else (
                lambda p, _s=self.strain_sampler: _s(_embed(p, idx, self.n))),
            label=self.label,
            forcing_quadratic=forcing_quadratic[idx],
            damping_displacement=damping_displacement[np.ix_(idx, idx, idx, idx)],
            damping_rate=damping_rate[np.ix_(idx, idx, idx, idx)],
            inertia=None if self.inertia is None else self.inertia[np.ix_(idx, idx, idx, idx)],
        )

    def inertia_force(self, p, v, a):
        """N[m, i, k, l] p_i (p_k a_l + v_k v_l), shape (..., n); zero without longitudinal inertia.

        Plain arithmetic on the arrays given (complex ones stay complex, for complex steps)."""
        p = np.asarray(p)
        if self.inertia is None:
            return np.zeros_like(p)
        return np.einsum("mikl,...i,...k,...l->...m", self.inertia, p, p, a) + \
            np.einsum("mikl,...i,...k,...l->...m", self.inertia, p, v, v)

    def internal_force(self, p, U=0.0):
        """Left side minus inertia and damping minus the right side, shape (n,) or (..., n)."""
        p = np.asarray(p, dtype=float)
        U = np.asarray(U)
        return - (U * U)[..., None] * self.forcing_quadratic + (
            p @ self.stiffness.T
            + np.einsum("kij,...i,...j->...k", self.quadratic, p, p)
            + np.einsum("kijl,...i,...j,...l->...k", self.cubic, p, p, p)
            - np.asarray(U)[..., None] * (
                self.forcing
                + p @ self.parametric_linear.T
                + np.einsum("kij,...i,...j->...k", self.parametric_quadratic, p, p)
            )
        )

    def peak_strain(self, p):
        """Largest |S| in the piezoceramic for modal coordinates p (shape (..., n))."""
        if self.strain_sampler is None:
            return np.full(np.shape(p)[:-1], np.nan)
        return self.strain_sampler(np.asarray(p, dtype=float))


def _embed(p, idx, n):
    full = np.zeros(np.shape(p)[:-1] + (n,))
    full[..., idx] = p
    return full
