"""The multi-harmonic balance residual of a :class:`~piezobeam.mhb.model.SteadyModel` (AFT).

With the coefficients Q (2H+1, n) of q(tau), tau = Omega t (:mod:`piezobeam.mhb.fourier`),

    R(Q) = K Q + Omega D (nabla Q) + Omega^2 M (nabla^2 Q) + P[force(q, U cos tau, v, a)],
    q = S Q,  v = Omega S nabla Q,  a = Omega^2 S nabla^2 Q,

S the synthesis at N samples and P the exact projection onto harmonics 0..H (v and a only
for models with ``rates`` 1 or 2).  The Jacobian is assembled exactly from ``force_jacobian``
(and ``force_rate_jacobian``) on the model's sparsity pattern: block (a, b) of entry (i, j)
of the pattern is

    P diag(df_ij/dq) S + Omega P diag(df_ij/dv) S nabla + Omega^2 P diag(df_ij/da) S nabla^2.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._frequency import keyword_arguments
from ..errors import ParameterError
from .fourier import fourier_basis, sample_count
from .model import is_sparse_model, linear_part, model_rates

__all__ = ["Balance", "DENSE_SIZE"]

DENSE_SIZE = 1000   # balances up to this size are assembled dense even for a sparse model: the
                    # harmonic blocks fill a fifth or more of the Jacobian (paper FE mesh, H = 5), and
                    # dense LU beats sparse LU plus sparse assembly there


class Balance:
    """Residual, Jacobian and derivatives of the balance of one model at H harmonics.

    Parameters
    ----------
    model : SteadyModel
    harmonics : int
        H >= 1; harmonics 0..H are balanced.
    samples : int, optional
        AFT sample count N; default :func:`~piezobeam.mhb.fourier.sample_count` (exact).

    Notes
    -----
    The unknown vector x has size n (2H + 1); see :mod:`piezobeam.mhb.fourier` for its layout.
    Matrices are scipy.sparse (CSC) when the model's are sparse and the balance has more than
    :data:`DENSE_SIZE` unknowns, dense ndarrays otherwise.
    Every method that depends on the frequency takes it keyword-only as ``omega=`` (rad/s),
    with ``voltage=`` (V) and ``damped=``; a positional frequency raises
    :class:`~piezobeam.errors.PiezobeamError`.  The engine's continuation calls the positional
    twins (``_evaluate``, ``_d_omega``, ...) so that the check costs nothing in its inner loop.
    ``damped=False`` (backbones) drops D and replaces ``force`` by the model's
    ``conservative_force`` when it has one.
    """

    def __init__(self, model, harmonics: int, samples: int | None = None):
        self.model = model
        self.harmonics = int(harmonics)
        self.basis = fourier_basis(self.harmonics, samples or sample_count(self.harmonics, model.degree))
        self.n = int(model.n)
        self.size = self.n * self.basis.size
        self.sparse = is_sparse_model(model) and self.size > DENSE_SIZE
        M, D, K = linear_part(model)
        if not self.sparse:
            M, D, K = (m.toarray() if sp.issparse(m) else m for m in (M, D, K))
        self.mass = M
        self._damping = D
        eye, nabla = np.eye(self.basis.size), self.basis.derivative
        kron = (lambda a, b: sp.kron(sp.csr_matrix(a), b, format="csc")) if self.sparse else np.kron
        self._stiff, self._damp, self._inert = kron(eye, K), kron(nabla, D), kron(nabla @ nabla, M)
        self._mass_blocks = kron(eye, M)
        self._nabla_mass = kron(nabla, M)
        self._damping_blocks = kron(eye, D)
        rows, cols = (np.asarray(a, dtype=int) for a in model.pattern)
        m = self.basis.size
        a = np.arange(m) * self.n
        self._jrow = np.broadcast_to(a[None, :, None] + rows[:, None, None], (rows.size, m, m)).ravel()
        self._jcol = np.broadcast_to(a[None, None, :] + cols[:, None, None], (rows.size, m, m)).ravel()
        self.rates = model_rates(model)
        self._rows, self._cols = rows, cols
        if self.rates:
            self._synth_rate = (self.basis.synthesis @ nabla, self.basis.synthesis @ nabla @ nabla)
            self._row_sum = sp.csr_matrix((np.ones(rows.size), (np.arange(rows.size), rows)),
                                          shape=(rows.size, self.n))

    def coefficients(self, x):
        """x as the (2H+1, n) coefficient array (a view)."""
        return np.asarray(x).reshape(self.basis.size, self.n)

    def samples(self, x):
        """q at the N sample phases, shape (N, n)."""
        return self.basis.synthesis @ self.coefficients(x)

    # The public methods: the frequency keyword-only, as omega= in rad/s.  Each is a thin
    # wrapper of a positional twin below, which the continuation's inner loop calls directly.

    @keyword_arguments()
    def linear_operator(self, *, omega, damped=True):
        """K + Omega D nabla + Omega^2 M nabla^2 on the coefficients, shape (size, size)."""
        return self._linear_operator(omega, damped)

    @keyword_arguments(positional=2)
    def rate_samples(self, x, *, omega):
        """(v, a) at the sample phases, each (N, n) in physical time (a is None when rates < 2)."""
        return self._rate_samples(x, omega)

    @keyword_arguments(positional=2)
    def force(self, x, *, omega, voltage, damped=True):
        """The model's force (``conservative_force`` when not ``damped``) at the samples, (N, n)."""
        return self._force(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def residual(self, x, *, omega, voltage, damped=True):
        """R(x) at (Omega in rad/s, U in V), shape (size,)."""
        return self._residual(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def force_jacobians(self, x, *, omega, voltage, damped=True):
        """(df/dq, df/dv, df/da) on the pattern at the samples, each (N, nnz) or None."""
        return self._force_jacobians(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def jacobian(self, x, *, omega, voltage, damped=True):
        """dR/dx, shape (size, size), CSC when the model is sparse."""
        return self._jacobian(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def evaluate(self, x, *, omega, voltage, damped=True):
        """(R(x), dR/dx) together: one synthesis and one linear operator.

        Uses the model's optional ``force_and_jacobian(q, u) -> (force, force_jacobian)`` when
        it has one (and no rate terms): one pass over the samples for both.
        """
        return self._evaluate(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def d_omega(self, x, *, omega, voltage=0.0, damped=True):
        """dR/dOmega, shape (size,); ``voltage`` matters only for models with rate terms."""
        return self._d_omega(x, omega, voltage, damped)

    @keyword_arguments(positional=2)
    def d_voltage(self, x, *, omega=None, voltage=None):
        """dR/dU, shape (size,).

        From the model's ``force_voltage`` at (Omega, U) when it has one, else from ``force``
        being affine in u (then Omega is needed only for models with rate terms).
        """
        return self._d_voltage(x, omega, voltage)

    def _linear_operator(self, omega, damped):
        op = self._stiff + omega**2 * self._inert
        return op + omega * self._damp if damped else op

    def _rate_samples(self, x, omega):
        if not self.rates:
            return None, None
        X = self.coefficients(x)
        v = omega * (self._synth_rate[0] @ X)
        return v, (omega**2 * (self._synth_rate[1] @ X) if self.rates >= 2 else None)

    def _force(self, x, omega, voltage, damped):
        q = self.samples(x)
        u = voltage * self.basis.cos_tau
        if not self.rates:
            return self.model.force(q, u)
        v, a = self._rate_samples(x, omega)
        f = self.model.force if damped else getattr(self.model, "conservative_force", self.model.force)
        return f(q, u, v, a)

    def _residual(self, x, omega, voltage, damped):
        f = self.basis.analysis @ self._force(x, omega, voltage, damped)
        return self._linear_operator(omega, damped) @ x + f.ravel()

    def _force_jacobians(self, x, omega, voltage, damped):
        q = self.samples(x)
        u = voltage * self.basis.cos_tau
        if not self.rates:
            return self.model.force_jacobian(q, u), None, None
        v, a = self._rate_samples(x, omega)
        if damped or not hasattr(self.model, "conservative_force"):
            jq = self.model.force_jacobian(q, u, v, a)
            jv, ja = self.model.force_rate_jacobian(q, u, v, a)
            return jq, jv, ja
        return _conservative_jacobians(self, q, u, v, a)

    def toeplitz_blocks(self, values, right=None):
        """P diag(values[:, e]) S (right) for each pattern entry e, shape (nnz, 2H+1, 2H+1)."""
        right = self.basis.synthesis if right is None else right
        return (self.basis.analysis[None, :, :] * values.T[:, None, :]) @ right

    def pattern_matrix(self, blocks):
        """The (size, size) matrix with ``blocks`` (nnz, 2H+1, 2H+1) at the pattern's entries (no linear part)."""
        if self.sparse:
            return sp.csc_matrix((blocks.ravel(), (self._jrow, self._jcol)), shape=(self.size, self.size))
        out = np.zeros((self.size, self.size))
        out[self._jrow, self._jcol] = blocks.ravel()
        return out

    def _jacobian(self, x, omega, voltage, damped):
        jq, jv, ja = self._force_jacobians(x, omega, voltage, damped)
        blocks = self.toeplitz_blocks(jq)
        if jv is not None:
            blocks = blocks + omega * self.toeplitz_blocks(jv, self._synth_rate[0])
        if ja is not None:
            blocks = blocks + omega**2 * self.toeplitz_blocks(ja, self._synth_rate[1])
        return self._with_linear(self._linear_operator(omega, damped), blocks)

    def _evaluate(self, x, omega, voltage, damped):
        both = getattr(self.model, "force_and_jacobian", None)
        if self.rates or both is None:
            return self._residual(x, omega, voltage, damped), self._jacobian(x, omega, voltage, damped)
        f, jq = both(self.basis.synthesis @ self.coefficients(x), voltage * self.basis.cos_tau)
        lin = self._linear_operator(omega, damped)
        residual = lin @ x + (self.basis.analysis @ f).ravel()
        return residual, self._with_linear(lin, self.toeplitz_blocks(jq))

    def _with_linear(self, lin, blocks):
        if self.sparse:
            nl = sp.csc_matrix((blocks.ravel(), (self._jrow, self._jcol)), shape=(self.size, self.size))
            return (lin + nl).tocsc()
        jac = np.array(lin)
        jac[self._jrow, self._jcol] += blocks.ravel()
        return jac

    def _apply(self, values, w):
        """sum over pattern entries e of values[:, e] w[:, cols[e]] into rows[e], shape (N, n)."""
        return np.asarray(self._row_sum.T @ (values * w[:, self._cols]).T).T

    def _d_omega(self, x, omega, voltage, damped):
        op = 2 * omega * self._inert
        out = (op + self._damp if damped else op) @ x
        if not self.rates:
            return out
        _, jv, ja = self._force_jacobians(x, omega, voltage, damped)
        X = self.coefficients(x)
        df = self._apply(jv, self._synth_rate[0] @ X)
        if ja is not None:
            df = df + 2 * omega * self._apply(ja, self._synth_rate[1] @ X)
        return out + (self.basis.analysis @ df).ravel()

    def _d_voltage(self, x, omega, voltage):
        q = self.samples(x)
        cos = self.basis.cos_tau
        rate_args = self._rate_samples(x, omega) if self.rates else ()
        if hasattr(self.model, "force_voltage"):
            if voltage is None:
                raise ParameterError("voltage", "d_voltage: this model's force is not affine in u; pass voltage=")
            dfu = self.model.force_voltage(q, voltage * cos, *rate_args)
            return (self.basis.analysis @ (dfu * cos[:, None])).ravel()
        df = self.model.force(q, cos, *rate_args) - self.model.force(q, np.zeros(q.shape[0]), *rate_args)
        return (self.basis.analysis @ df).ravel()

    def output_coefficients(self, x):
        """Coefficients of output @ q(tau), shape (..., 2H+1) for x of shape (..., size)."""
        x = np.asarray(x)
        return x.reshape(x.shape[:-1] + (self.basis.size, self.n)) @ self.model.output

    @keyword_arguments()
    def linear_solution(self, *, omega, voltage):
        """The response linearised about q = 0: one Newton step from x = 0."""
        zero = np.zeros(self.size)
        return zero - _solve(self._jacobian(zero, omega, voltage, True),
                             self._residual(zero, omega, voltage, True))


def _conservative_jacobians(balance, q, u, v, a):
    """Jacobians of ``conservative_force`` on the pattern: the model's
    ``conservative_force_jacobian`` when present, else central differences per coordinate."""
    model = balance.model
    exact = getattr(model, "conservative_force_jacobian", None)
    if exact is not None:
        return exact(q, u, v, a)
    rows, cols = balance._rows, balance._cols
    out = []
    for which, arg in enumerate((q, v, a)):
        if arg is None:
            out.append(None)
            continue
        jac = np.zeros((q.shape[0], rows.size))
        for j in np.unique(cols):
            h = 1e-6 * max(1.0, float(np.abs(arg[:, j]).max()))
            plus, minus = [list((q, v, a)) for _ in range(2)]
            for args, sign in ((plus, 1.0), (minus, -1.0)):
                shifted = arg.copy()
                shifted[:, j] += sign * h
                args[which] = shifted
            d = (model.conservative_force(plus[0], u, plus[1], plus[2])
                 - model.conservative_force(minus[0], u, minus[1], minus[2])) / (2 * h)
            sel = cols == j
            jac[:, sel] = d[:, rows[sel]]
        out.append(jac)
    return tuple(out)


def _solve(a, b):
    """a^-1 b, or the least-squares solution of smallest norm when a is singular."""
    if sp.issparse(a):
        from scipy.sparse.linalg import lsqr, spsolve
        with np.errstate(all="ignore"):
            try:
                x = spsolve(a.tocsc(), b)
            except RuntimeError:
                x = np.full(b.shape, np.nan)
        return x if np.all(np.isfinite(x)) else lsqr(a, b, atol=1e-14, btol=1e-14)[0]
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(a, b, rcond=None)[0]
