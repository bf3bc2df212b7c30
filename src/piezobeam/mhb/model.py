"""The model protocol of the steady-state engine.

Every model the engine serves has the form

    M q'' + D q' + K q + force(q, u(t)[, v, a]) = 0,    u(t) = U cos(Omega t),

where ``force`` holds everything except the linear part: the non-linear internal force
f_nl(q) minus the excitation u e(q) (which includes the constant forcing e(0)).  ``force`` is
affine in u unless the model provides ``force_voltage``; it depends on the velocity
v = dq/dt (``rates`` >= 1) and the acceleration a = d2q/dt2 (``rates`` == 2) when the model
says so.  The engine knows nothing else about the model; adapters for the Ritz model, the
finite elements and reduced-model files implement this protocol.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError

__all__ = ["SteadyModel", "is_sparse_model", "linear_part", "model_rates"]


@runtime_checkable
class SteadyModel(Protocol):
    """What the engine needs of a model (structural typing, nothing to inherit).

    Attributes
    ----------
    n : int
        Number of coordinates q.
    degree : int
        Highest total degree of ``force`` in all its arguments (q, u, v, a) jointly (>= 1);
        the AFT sample count follows from it.
    mass, damping, stiffness : ndarray or scipy.sparse matrix, shape (n, n)
        M, D and the linear stiffness K at u = 0.
    output : ndarray, shape (n,)
        The reported displacement (m) is ``output @ q``.
    pattern : tuple of ndarray, each shape (nnz,)
        (rows, cols) of the nonzeros of d force / d q.

    Optional members
    ----------------
    rates : int, default 0
        0: ``force`` depends on (q, u) only and is called ``force(q, u)``.  1: also on the
        velocity v; 2: also on the acceleration a (physical time, SI units).  When >= 1 the
        engine calls ``force(q, u, v, a)`` and ``force_jacobian(q, u, v, a)`` with q, v, a of
        shape (N, n), u of shape (N,), and ``a`` None when ``rates == 1``.
    force_rate_jacobian(q, u, v, a) -> (dv, da)
        Required when ``rates >= 1``: d force[rows] / d v[cols] and d force[rows] / d a[cols]
        on ``pattern``, each (N, nnz); ``da`` is None when ``rates == 1``.
    force_voltage(q, u, v=None, a=None) -> ndarray, shape (N, n)
        d force / d u; when absent ``force`` is affine in u.  Models whose force is not affine
        in u (electrostriction: quadratic) provide it.
    conservative_force(q, u, v, a) -> ndarray, shape (N, n)
        The conservative part of ``force`` (e.g. the q^2 q'' and q q'^2 terms of geometric
        inertia, without dissipative rate terms), used by the undamped problem
        (``damped=False``: backbones); absent = the whole force.  Its Jacobians come from an
        optional ``conservative_force_jacobian(q, u, v, a) -> (dq, dv, da)`` on ``pattern``,
        else from central differences (Newton converges to the same states).
    peak_strain(q) -> ndarray, shape (N,)
        Largest strain magnitude of the states q (N, n); reported per point when present.
    """

    # read-only members: frozen dataclasses and plain classes alike provide them
    @property
    def n(self) -> int: ...

    @property
    def degree(self) -> int: ...

    @property
    def mass(self) -> object: ...

    @property
    def damping(self) -> object: ...

    @property
    def stiffness(self) -> object: ...

    @property
    def output(self) -> np.ndarray: ...

    @property
    def pattern(self) -> tuple: ...

    def force(self, q, u):
        """f_nl(q) - u e(q) at samples q (N, n), u (N,); returns (N, n)."""

    def force_jacobian(self, q, u):
        """d force[rows] / d q[cols] at the samples; returns (N, nnz)."""


def model_rates(model) -> int:
    """The model's ``rates`` (0, 1 or 2; 0 when absent)."""
    rates = getattr(model, "rates", 0)
    if isinstance(rates, bool) or rates not in (0, 1, 2):
        raise ParameterError("rates", f"the model's rates must be 0, 1 or 2, got {rates!r}")
    return int(rates)


def is_sparse_model(model) -> bool:
    """True when any of the model's matrices is a scipy.sparse matrix."""
    return any(sp.issparse(m) for m in (model.mass, model.damping, model.stiffness))


def linear_part(model):
    """(M, D, K) as CSR matrices when the model is sparse, dense float arrays otherwise."""
    if is_sparse_model(model):
        return tuple(sp.csr_matrix(m, dtype=float) for m in (model.mass, model.damping, model.stiffness))
    return tuple(np.asarray(m, dtype=float) for m in (model.mass, model.damping, model.stiffness))


from .polynomial import PolynomialModel, oscillator_model  # noqa: E402  (re-exported)

__all__ += ["PolynomialModel", "oscillator_model"]
