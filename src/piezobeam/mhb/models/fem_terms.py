"""One FE steady model with pointwise extra terms summed on it.

The finite-element steady model (:mod:`.fem`) carries the section law.  Everything else
the finite elements know is a *term* evaluated point by point on the same Hermite
interpolation and added to its force: the non-linear material damping
(:mod:`.fem_damping`), mid-plane stretching (:mod:`piezobeam.geometry.fe`) and the
inextensible beam's curvature and inertia (:mod:`piezobeam.geometry.fe_inextensible`).
:func:`compose` sums any of them on one base model:

    force = base.force(q, u) + sum_t t.force(q, u, v, a),

with the Jacobians, the voltage derivative and the linear stiffness summed alike.  The
result is a SteadyModel of the engine (:mod:`piezobeam.mhb.model`) whose ``rates`` is the
largest of its terms' (0 none, 1 the velocity, 2 the acceleration) and whose pattern is the
base model's band unless a term couples every DOF (then dense).  ``conservative_force``
leaves out the dissipative terms (backbones of a lossy geometric beam are its conservative
ones).  So a lossy system with non-linear geometry is one base model and two terms.

A term (structural typing, nothing to inherit) has

- ``rates`` (0, 1 or 2), ``degree`` (total degree of its force), ``dense`` (its Jacobians
  are (N, n, n) arrays; otherwise (N, nnz) on the base model's pattern), ``dissipative``
  and ``stiffness`` (a linear stiffness it moves into K, or None);
- ``force(q, u, v, a) -> (N, n)``;
- ``jacobians(q, u, v, a) -> (dq, dv, da)``, each None where the force does not depend on
  that argument;
- ``force_voltage(q, u, v, a) -> (N, n)`` or None (no dependence on u).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import scipy.sparse as sp

from ...errors import PiezobeamError
from ._arrays import dense_pattern

__all__ = ["FETerm", "FETermModel", "compose"]


class FETerm(Protocol):
    """A pointwise term of an FE model (module docstring)."""

    rates: int
    degree: int
    dense: bool
    dissipative: bool
    stiffness: Any

    def force(self, q, u, v, a) -> np.ndarray: ...

    def jacobians(self, q, u, v, a) -> tuple: ...

    def force_voltage(self, q, u, v, a) -> np.ndarray | None: ...


@dataclass(frozen=True, eq=False)
class FETermModel:
    """An FE steady model plus pointwise terms (module docstring); build it with :func:`compose`.

    Attributes
    ----------
    base : FEMSteadyModel
        The geometrically linear, loss-free FE model (:func:`piezobeam.mhb.models.fem_model`).
    terms : tuple of FETerm
    n, degree, mass, damping, stiffness, output, pattern, point, rates
        The SteadyModel members: the base's, with the degree and rates the largest of all,
        the terms' linear stiffness added, and a dense pattern when a term is dense.
    """

    base: Any = field(repr=False)
    terms: tuple
    n: int = field(init=False)
    degree: int = field(init=False)
    rates: int = field(init=False)
    stiffness: Any = field(init=False, repr=False)
    pattern: tuple = field(init=False, repr=False)
    dense: bool = field(init=False, repr=False)

    def __post_init__(self):
        base, terms = self.base, self.terms
        stiffness = base.stiffness
        for term in terms:
            if term.stiffness is not None:
                dense = stiffness.toarray() if sp.issparse(stiffness) else np.asarray(stiffness)
                stiffness = sp.csr_matrix(dense + term.stiffness)
        dense = any(term.dense for term in terms)
        for name, value in (("n", base.n), ("degree", max([base.degree] + [t.degree for t in terms])),
                            ("rates", max([0] + [t.rates for t in terms])), ("stiffness", stiffness),
                            ("pattern", dense_pattern(base.n) if dense else base.pattern), ("dense", dense)):
            object.__setattr__(self, name, value)

    # -- the base model's members ----------------------------------------------------
    @property
    def mass(self):
        return self.base.mass

    @property
    def damping(self):
        return self.base.damping

    @property
    def output(self) -> np.ndarray:
        return self.base.output

    @property
    def point(self) -> float:
        return self.base.point

    @property
    def fe_model(self):
        return self.base.fe_model

    def peak_strain(self, q) -> np.ndarray:
        """The base model's peak ceramic strain (bending strain only)."""
        return self.base.peak_strain(q)

    def term(self, kind: type):
        """The first term that is an instance of ``kind``; PiezobeamError if there is none."""
        for t in self.terms:
            if isinstance(t, kind):
                return t
        raise PiezobeamError(f"this FE model has no {kind.__name__} term")

    # -- sums over the terms ---------------------------------------------------------
    def _arguments(self, q, u, v, a):
        q = np.asarray(q, dtype=float)
        u = np.asarray(u, dtype=float)
        v = None if v is None else np.asarray(v, dtype=float)
        a = None if a is None else np.asarray(a, dtype=float)
        return q, u, v, a

    def _force(self, q, u, v, a, terms) -> np.ndarray:
        q, u, v, a = self._arguments(q, u, v, a)
        out = self.base.force(q, u)
        for term in terms:
            out = out + term.force(q, u, v, a)
        return out

    def _on_pattern(self, base_part, parts, shape) -> np.ndarray:
        """The sum of a base Jacobian (on the base pattern, or None) and the terms' parts."""
        N, n = shape
        if self.dense:
            out = np.zeros((N, n, n))
            rows, cols = self.base.pattern
            if base_part is not None:
                out[:, rows, cols] = base_part
            for term, part in parts:
                if part is None:
                    continue
                if term.dense:
                    out += part
                else:
                    out[:, rows, cols] += part
            return out.reshape(N, n * n)
        total = np.zeros((N, len(self.pattern[0]))) if base_part is None else np.array(base_part, dtype=float)
        for _, part in parts:
            if part is not None:
                total = total + part
        return total

    def _jacobians(self, q, u, v, a, terms):
        q, u, v, a = self._arguments(q, u, v, a)
        parts = [(term, term.jacobians(q, u, v, a)) for term in terms]
        shape = q.shape
        dq = self._on_pattern(self.base.force_jacobian(q, u), [(t, j[0]) for t, j in parts], shape)
        dv = self._on_pattern(None, [(t, j[1]) for t, j in parts], shape) if self.rates >= 1 else None
        da = self._on_pattern(None, [(t, j[2]) for t, j in parts], shape) if self.rates >= 2 else None
        return dq, dv, da

    def _conservative_terms(self) -> tuple:
        return tuple(t for t in self.terms if not t.dissipative)

    # -- the SteadyModel protocol ----------------------------------------------------
    def force(self, q, u, v=None, a=None) -> np.ndarray:
        """base force(q, u) + the terms' forces, shape (N, n)."""
        return self._force(q, u, v, a, self.terms)

    def force_jacobian(self, q, u, v=None, a=None) -> np.ndarray:
        """d force / d q on :attr:`pattern`, shape (N, nnz)."""
        return self._jacobians(q, u, v, a, self.terms)[0]

    def force_rate_jacobian(self, q, u, v, a=None):
        """(d force / d v, d force / d a) on :attr:`pattern`, each (N, nnz); None above ``rates``."""
        return self._jacobians(q, u, v, a, self.terms)[1:]

    def force_voltage(self, q, u, v=None, a=None) -> np.ndarray:
        """d force / d u, shape (N, n)."""
        q, u, v, a = self._arguments(q, u, v, a)
        out = self.base.force_voltage(q, u)
        for term in self.terms:
            extra = term.force_voltage(q, u, v, a)
            if extra is not None:
                out = out + extra
        return out

    def conservative_force(self, q, u, v=None, a=None) -> np.ndarray:
        """The force without the dissipative terms, shape (N, n)."""
        return self._force(q, u, v, a, self._conservative_terms())

    def conservative_force_jacobian(self, q, u, v=None, a=None):
        """(d/dq, d/dv, d/da) of :meth:`conservative_force` on :attr:`pattern` (None above ``rates``)."""
        return self._jacobians(q, u, v, a, self._conservative_terms())


def compose(base, terms) -> Any:
    """``base`` with ``terms`` summed on it; ``base`` itself when there are none.

    A base that is an :class:`FETermModel` already keeps its terms, the new ones follow.
    """
    terms = tuple(terms)
    if isinstance(base, FETermModel):
        base, terms = base.base, base.terms + terms
    return FETermModel(base, terms) if terms else base
