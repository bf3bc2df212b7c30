"""Standard errors and identifiability from the Jacobian of the residuals.

With r(x) the residual vector (n points) and J = dr/dx at the solution, in the
dimensionless coordinates x = v / scale of :mod:`piezobeam.identify.parameters`:

- covariance of x: sigma^2 (J^T J)^+ on the determined directions, sigma^2 = r^T r / (n - rank)
  (dof-corrected); for a robust loss, J and r are weighted by the loss' IRLS weights at the
  solution;
- singular values s_1 >= ... of the column-scaled J D, D = diag(1 / |J_i|) (columns of unit
  length, so the values measure collinearity and do not depend on the parameter scales);
  a column with |J_i| <= 1e-9 (a change of the parameter by its whole scale does not move
  the residuals) is a null direction by itself; numerical rank = #{s_i > rtol s_1};
- determined combinations: the right singular vectors v_i with s_i above the tolerance,
  i.e. the functionals v_i . D^-1 x, with standard error sigma / s_i; the others span the
  null space, the directions D v_i of x that do not change the fit;
- a parameter is determined individually when its unit vector has (almost) no component in
  the null space, both of the data Jacobian at the solution and of the *structural*
  Jacobian of the single-mode coefficients at a generic point.  The second test catches
  parameters that are only determined because a partner sits at zero (gamma2 contains
  E1 d1: with E1 = 0, d31^(1) has no effect and d31^(2) looks determined though it is only
  fixed together with E1 d1).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import PiezobeamError

__all__ = ["central_jacobian", "pseudo_covariance", "Subspaces", "subspaces", "irls_weights",
           "independent_set", "ROBUST_LOSSES", "check_loss"]

NULL_COMPONENT = 1e-3  # largest null-space component of a parameter counted as determined
NO_EFFECT = 1e-9  # column norm below which a parameter does not move the residuals


def central_jacobian(fun, x, lower=None, upper=None, step=1e-5) -> np.ndarray:
    """dfun/dx (n, p) by central differences, one-sided at a bound; the package's one difference
    quotient.  ``step`` (scalar or (p,)) is relative: h_i = step_i max(1, |x_i|)."""
    x = np.asarray(x, float)
    lower = np.full(x.size, -np.inf) if lower is None else lower
    upper = np.full(x.size, np.inf) if upper is None else upper
    steps = np.broadcast_to(np.asarray(step, float), x.shape)
    columns = []
    for i in range(x.size):
        h = steps[i] * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i], down[i] = min(x[i] + h, upper[i]), max(x[i] - h, lower[i])
        width = up[i] - down[i]
        columns.append((np.asarray(fun(up), float) - np.asarray(fun(down), float)) / width if width else None)
    n = next((c.size for c in columns if c is not None), np.asarray(fun(x)).size if x.size else 0)
    return np.stack([np.zeros(n) if c is None else c for c in columns], axis=1) if columns else np.zeros((n, 0))


#: rho'(z) of every robust loss of scipy's least_squares, z = (r / f_scale)^2: the IRLS weight.
ROBUST_LOSSES: Mapping[str, Callable[[np.ndarray], np.ndarray]] = MappingProxyType({
    "linear": np.ones_like, "soft_l1": lambda z: 1.0 / np.sqrt(1.0 + z),
    "huber": lambda z: np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0))),
    "cauchy": lambda z: 1.0 / (1.0 + z), "arctan": lambda z: 1.0 / (1.0 + z * z)})


def check_loss(name: str) -> str:
    """``name`` if it is a loss of :data:`ROBUST_LOSSES`, else PiezobeamError."""
    if not isinstance(name, str) or name not in ROBUST_LOSSES:
        raise PiezobeamError(f"unknown loss {name!r}; expected one of {', '.join(ROBUST_LOSSES)}")
    return name


def irls_weights(residuals, loss: str, f_scale: float) -> np.ndarray:
    """rho'(z) of the loss called ``loss`` at z = (r / f_scale)^2, shape (n,)."""
    return ROBUST_LOSSES[check_loss(loss)]((np.asarray(residuals, float) / f_scale) ** 2)


def pseudo_covariance(data: Subspaces, sigma2: float) -> np.ndarray:
    """sigma^2 D V_r^T S_r^-2 V_r D (p, p): the covariance of x on the determined directions of
    the (weighted) residual Jacobian analysed in ``data``.
    """
    r = data.rank
    p = data.vectors.shape[1]
    if r == 0:
        return np.zeros((p, p))
    V, s, D = data.vectors[:r], data.singular_values[:r], data.column_scale
    return D[:, None] * ((V.T / s**2) @ V * sigma2) * D[None, :]


@dataclass(frozen=True, eq=False)
class Subspaces:
    """Singular-value analysis of a Jacobian with columns scaled to unit length (module docstring).

    ``singular_values`` of J D, D = diag(1 / |J_i|) (zero for columns without effect), with the
    right singular ``vectors`` as rows; ``column_norms`` |J_i|; ``null_component`` the norm of
    each parameter's unit vector projected on the null space.
    """

    singular_values: np.ndarray
    vectors: np.ndarray
    column_norms: np.ndarray
    rank: int
    rtol: float
    null_component: np.ndarray

    @property
    def determined(self) -> np.ndarray:
        """Mask, shape (p,): parameters without a null-space component."""
        return self.null_component < NULL_COMPONENT

    @property
    def null_space(self) -> np.ndarray:
        """Null-space basis as rows (column-scaled coordinates), shape (p - rank, p)."""
        return self.vectors[self.rank:]

    @property
    def column_scale(self) -> np.ndarray:
        """D: 1 / |J_i| (0 for columns without effect), shape (p,)."""
        with np.errstate(divide="ignore"):
            return np.where(self.column_norms > 0, 1.0 / np.where(self.column_norms > 0, self.column_norms, 1.0), 0.0)


def subspaces(J, rtol: float, atol: float = NO_EFFECT) -> Subspaces:
    """SVD, numerical rank and null-space components of J (n, p), columns scaled to unit length;
    a column with |J_i| <= atol is a null direction by itself.
    """
    J = np.asarray(J, float)
    p = J.shape[1]
    norms = np.linalg.norm(J, axis=0) if J.size else np.zeros(p)
    effective = norms > atol
    s = np.zeros(p)
    V = np.eye(p)
    rank = 0
    if effective.any():
        Je = J[:, effective] / norms[effective]
        k = int(effective.sum())
        # thin SVD: only the k x k right factor is needed, never the n x n left one (memory
        # O(n k)); with fewer rows than columns the full factor completes the null space
        _, se, Vt = np.linalg.svd(Je, full_matrices=Je.shape[0] < k)
        se = np.concatenate([se, np.zeros(k - se.size)])[:k]
        rank = int(np.sum(se > rtol * se[0])) if se[0] > 0 else 0
        idx = np.flatnonzero(effective)
        rows = np.zeros((k, p))
        rows[:, idx] = Vt
        s[:k] = se
        V = np.vstack([rows, np.eye(p)[~effective]])
    null = V[rank:]
    component = np.sqrt(np.sum(null**2, axis=0)) if null.size else np.zeros(p)
    return Subspaces(s, V, np.where(effective, norms, 0.0), rank, rtol, component)


def independent_set(J, names, priority, rtol: float, required=(), atol: float = NO_EFFECT) -> list[str]:
    """A largest set of columns of J of full numerical rank, chosen greedily (unit-length columns,
    those without effect never): ``required`` first, then in ``priority`` order.
    """
    J = np.asarray(J, float)
    norms = np.linalg.norm(J, axis=0)
    order = list(required) + [n for n in priority if n in names and n not in required]
    order += [n for n in names if n not in order]
    chosen: list[str] = []
    for n in order:
        if norms[names.index(n)] <= atol:
            continue
        trial = chosen + [n]
        idx = [names.index(t) for t in trial]
        sv = np.linalg.svd(J[:, idx] / norms[idx], compute_uv=False)
        if sv.size == len(trial) and sv[-1] > rtol * sv[0]:
            chosen = trial
    return chosen
