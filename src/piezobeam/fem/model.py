"""The enthalpy of section 3 discretised by cubic Hermite beam elements (section 6).

With w = N q on every element and kappa = B q, the Lagrangian (19) becomes

    L = 1/2 q'^T M q' - Pi(q, U),      Pi(q, U) = int H_L(kappa(x), U) dx,

H_L being the section law of :mod:`piezobeam.system.section` (it already carries the
chosen convention).  Lagrange's equations with Rayleigh damping (eq. 28) read

    M q'' + D q' + f_int(q, U) = 0,    f_int = dPi/dq = int B^T M(kappa, U) dx,

so the electrical forcing is part of -dPi/dq (a lossy section adds the non-linear material
damping f_d(q, q'), :attr:`FEModel.material_damping`).  Its linear part is the load vector per
volt ``load = -int B^T Gamma0 dx`` (the virtual work of U Gamma0 delta kappa), and the
linear stiffness is K = int B^T EI B dx.  Every integral uses Gauss quadrature exact for
the polynomial degree of its integrand (kappa is linear on an element).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..errors import PiezobeamError
from ..system import PiezoBeam
from .assembly import Assembler
from .damping import MaterialDamping, material_damping
from .hermite import curvature_matrix, gauss_rule, points_for_degree, shape_functions
from .mesh import Mesh, build_mesh

__all__ = ["FEModel", "as_model"]


@dataclass(frozen=True, eq=False)
class FEModel:
    """Matrices and non-linear forces of a meshed piezo-beam, on the free DOFs.

    Build it with :meth:`from_system`.  DOF vectors ``q`` have shape (..., n): the
    free (w, w') DOFs in node order, in m and rad.

    Attributes
    ----------
    system : PiezoBeam
    mesh : Mesh
    """

    system: PiezoBeam
    mesh: Mesh

    @classmethod
    def from_system(cls, system: PiezoBeam, elements: int | None = None, size: float | None = None,
                    **mesh_options) -> FEModel:
        """Mesh ``system`` (see :func:`~piezobeam.fem.mesh.build_mesh`) and build the model.

        Examples
        --------
        >>> from piezobeam.system import default_system
        >>> FEModel.from_system(default_system()).n
        26
        """
        if system.beam.geometry != "linear":
            from ..errors import ConfigError
            raise ConfigError("beam.geometry",
                              f"the finite elements are geometrically linear; geometry = "
                              f"{system.beam.geometry!r} is modelled by the Ritz model (and on the elements by "
                              "piezobeam.geometry.fe.fe_stretching_model or "
                              "piezobeam.geometry.fe_inextensible.fe_inextensible_model)")
        return cls(system, build_mesh(system, elements=elements, size=size, **mesh_options))

    # -- element data --------------------------------------------------------------
    @cached_property
    def assembler(self) -> Assembler:
        m = self.mesh
        return Assembler(m.element_dofs, m.free_dofs, m.n_dofs)

    @property
    def n(self) -> int:
        """Number of free DOFs."""
        return self.assembler.n

    def _sections(self):
        return [self.mesh.segments[s].section for s in self.mesh.segment_of]

    @cached_property
    def moment_law(self) -> np.ndarray:
        """m[e, n, j], shape (n_elements, deg + 1, 3): M = sum m_nj kappa^n U^j on element e."""
        laws = [s.moment_law for s in self._sections()]
        rows = max(l.shape[0] for l in laws)
        cols = max(l.shape[1] for l in laws)
        out = np.zeros((len(laws), rows, cols))
        for e, l in enumerate(laws):
            out[e, : l.shape[0], : l.shape[1]] = l
        return out

    @cached_property
    def enthalpy_law(self) -> np.ndarray:
        """a[e, i, j]: H_L = sum a_ij kappa^i U^j on element e, J/m."""
        rows, cols = self.moment_law.shape[1] + 1, self.moment_law.shape[2]
        out = np.zeros((self.mesh.n_elements, rows, cols))
        for e, s in enumerate(self._sections()):
            out[e, : s.law.shape[0], : s.law.shape[1]] = s.law
        return out

    @cached_property
    def rho_A(self) -> np.ndarray:
        """Mass per unit length of every element, kg/m."""
        return np.array([s.rho_A for s in self._sections()])

    @cached_property
    def EI(self) -> np.ndarray:
        """Short-circuit bending stiffness of every element, N m^2."""
        return self.moment_law[:, 1, 0].copy()

    @cached_property
    def piezo_fibre(self) -> np.ndarray:
        """Largest |zeta| in a piezo layer of every element (0 where none), m."""
        return np.array([s.piezo_fibre for s in self._sections()])

    @cached_property
    def _quadrature(self):
        """Gauss points exact for the degree of B^T M(kappa) (= that of H_L and K_T)."""
        xi, w = gauss_rule(points_for_degree(self.moment_law.shape[1]))
        h = self.mesh.lengths[:, None]
        return curvature_matrix(xi[None, :], h), w[None, :] * h  # (ne, ng, 4), (ne, ng)

    # -- linear matrices -----------------------------------------------------------
    @cached_property
    def mass(self) -> sp.csr_matrix:
        """Consistent mass M = int rho_A N^T N dx, shape (n, n), kg (and kg m, kg m^2)."""
        return self.assembler.sparse(self._element_mass)

    @cached_property
    def _element_mass(self) -> np.ndarray:
        xi, w = gauss_rule(4)
        h = self.mesh.lengths[:, None]
        N = shape_functions(xi[None, :], h)
        W = w[None, :] * h * self.rho_A[:, None]
        return np.einsum("eg,egi,egj->eij", W, N, N)

    @cached_property
    def _element_stiffness(self) -> np.ndarray:
        B, W = self._quadrature
        return np.einsum("eg,egi,egj->eij", W * self.EI[:, None], B, B)

    @cached_property
    def stiffness(self) -> sp.csr_matrix:
        """Linear (short-circuit) stiffness K = int EI B^T B dx, shape (n, n)."""
        return self.assembler.sparse(self._element_stiffness)

    @cached_property
    def damping(self) -> sp.csr_matrix:
        """Rayleigh damping D = alpha M + beta K, eq. (28)."""
        return self.system.damping.matrix(self.mass, self.stiffness).tocsr()

    @cached_property
    def _element_damping(self) -> np.ndarray:
        return self.system.damping.matrix(self._element_mass, self._element_stiffness)

    @cached_property
    def mass_band(self) -> np.ndarray:
        """M in the band storage of :meth:`Assembler.band`, shape (10, n)."""
        return self.assembler.band(self._element_mass)

    @cached_property
    def damping_band(self) -> np.ndarray:
        """D in band storage, shape (10, n)."""
        return self.assembler.band(self._element_damping)

    @cached_property
    def material_damping(self) -> MaterialDamping | None:
        """The non-linear material damping f_d(q, v) of the sections (:mod:`.damping`), or None
        when no section has ``strain_damping_2`` or ``rate_damping_3``."""
        return material_damping(self)

    @cached_property
    def load(self) -> np.ndarray:
        """Electrical load per volt, -int B^T Gamma0 dx, shape (n,), N/V (N m/V on slopes).

        The part of -f_int(0, U) odd in U, so that an electrostrictive U^2 term does not enter.
        """
        z = np.zeros(self.n)
        return 0.5 * (self.internal_force(z, -1.0) - self.internal_force(z, 1.0))

    # -- non-linear forces ---------------------------------------------------------
    def _coefficients(self, U) -> np.ndarray:
        """c[..., e, n] = sum_j m_enj U^j, shape U.shape + (n_elements, deg + 1)."""
        U = np.asarray(U, dtype=float)
        powers = U[..., None] ** np.arange(self.moment_law.shape[2])
        if U.ndim == 0:
            return self.moment_law @ powers
        return np.einsum("enj,...j->...en", self.moment_law, powers)

    @cached_property
    def _weighted(self):
        """W B, shape (ne, ng, 4), and W B_i B_j, shape (ne, ng, 16), at the Gauss points."""
        B, W = self._quadrature
        WB = W[..., None] * B
        return WB, (WB[..., :, None] * B[..., None, :]).reshape(B.shape[:2] + (16,))

    def curvature(self, q) -> np.ndarray:
        """kappa at the Gauss points, shape (..., n_elements, n_gauss), 1/m."""
        B, _ = self._quadrature
        qe = self.assembler.gather(q)
        return np.einsum("egi,...ei->...eg", B, qe)

    def moment(self, q, U) -> np.ndarray:
        """Bending moment at the Gauss points, shape (..., n_elements, n_gauss), N m.

        ``U`` broadcasts against the leading shape of ``q``.
        """
        return _horner(self._coefficients(U), self.curvature(q))

    def internal_force(self, q, U) -> np.ndarray:
        """f_int(q, U) = dPi/dq = int B^T M(kappa, U) dx, shape (..., n).

        Parameters
        ----------
        q : array_like, shape (..., n)
        U : float or array_like, broadcastable to ``q.shape[:-1]``
            Voltage, V.
        """
        WB, _ = self._weighted
        q = np.asarray(q, dtype=float)
        if q.ndim == 1 and np.ndim(U) == 0:  # one state: the time integrator's hot path
            moment = self._moment_1d(q, float(U))
            return self.assembler.vector(np.einsum("egi,eg->ei", WB, moment))
        moment = self.moment(q, U)
        return self.assembler.vector(np.einsum("egi,...eg->...ei", WB, moment))

    def _moment_1d(self, q: np.ndarray, U: float) -> np.ndarray:
        B, _ = self._quadrature
        kappa = np.einsum("egi,ei->eg", B, self.assembler.gather(q))
        c = self._coefficients_1d(U)
        out = c[-1] * kappa
        for n in range(len(c) - 2, 0, -1):
            out += c[n]
            out *= kappa
        out += c[0]
        return out

    def _coefficients_1d(self, U: float) -> np.ndarray:
        """c[n, e, 1] for one voltage, cached for repeated calls at the same U."""
        cache = self.__dict__.setdefault("_coefficient_cache", {})
        c = cache.get(U)
        if c is None:
            if len(cache) > 4:
                cache.clear()
            c = cache[U] = np.ascontiguousarray(self._coefficients(U).T[:, :, None])
        return c

    def _slope(self, q, U) -> np.ndarray:
        """dM/dkappa at the Gauss points, shape (..., ne, ng)."""
        c = self._coefficients(U)
        return _horner(c[..., 1:] * np.arange(1, c.shape[-1]), self.curvature(q))

    def element_tangents(self, q, U) -> np.ndarray:
        """Element tangents int B_i B_j dM/dkappa dx, shape (..., n_elements, 16) (row-major 4 x 4)."""
        _, WBB = self._weighted
        return np.einsum("egk,...eg->...ek", WBB, self._slope(q, U))

    def _element_tangent(self, q, U) -> np.ndarray:
        return self.element_tangents(q, U).reshape(-1, 4, 4)

    def tangent(self, q, U) -> sp.csr_matrix:
        """K_T = d f_int / dq = int B^T (dM/dkappa) B dx, shape (n, n), for one state q (n,)."""
        return self.assembler.sparse(self._element_tangent(q, U))

    def tangent_band(self, q, U) -> np.ndarray:
        """K_T in the band storage of :meth:`Assembler.band`, shape (10, n)."""
        return self.assembler.band(self._element_tangent(q, U))

    def tangent_dense(self, q, U) -> np.ndarray:
        """K_T for a batch of states q (..., n) as dense arrays, shape (..., n, n) (small models)."""
        ke = self.element_tangents(q, U)
        lead = ke.shape[:-2]
        out = np.zeros(lead + (self.n, self.n))
        rows, cols, entries = self.assembler._rows, self.assembler._cols, self.assembler._entries
        flat = ke.reshape(lead + (-1,))[..., entries]
        np.add.at(out, (..., rows, cols), flat)  # type: ignore[arg-type]  # numpy's stub: no Ellipsis
        return out

    def enthalpy(self, q, U) -> np.ndarray:
        """Pi(q, U) = int H_L(kappa, U) dx, J, shape q.shape[:-1]."""
        _, W = self._quadrature
        U = np.asarray(U, dtype=float)
        powers = U[..., None] ** np.arange(self.enthalpy_law.shape[2])
        a = np.einsum("enj,...j->...en", self.enthalpy_law, powers)
        density = _horner(a, self.curvature(q))
        return np.einsum("eg,...eg->...", W, density)

    # -- fields --------------------------------------------------------------------
    def interpolation(self, x, derivative: int = 0) -> np.ndarray:
        """Matrix N with w^(k)(x) = N @ q, shape (len(x), n), from the Hermite interpolation."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        e, xi = self.mesh.locate(x)
        values = shape_functions(xi, self.mesh.lengths[e], derivative)
        dofs = self.mesh.element_dofs[e]
        full = np.zeros((len(x), self.mesh.n_dofs))
        np.add.at(full, (np.arange(len(x))[:, None], dofs), values)
        return full[:, self.mesh.free_dofs]

    def softening_note(self, q, U) -> str:
        """A sentence for error messages if dM/dkappa < 0 somewhere at state (q, U), else ''.

        A negative section tangent means the moment-curvature law is past its peak: the
        strain polynomial is used far outside the range it was fitted in, and the beam
        equation loses its stiffness against short waves.
        """
        slope = self._slope(q, U)
        e, g = np.unravel_index(np.argmin(slope), slope.shape)
        if slope[e, g] >= 0:
            return ""
        strain = float(self.peak_strain(q))
        x = self.mesh.nodes[e] + 0.5 * self.mesh.lengths[e]
        return (f"; the section tangent dM/dkappa fell to {slope[e, g]:.3g} N m^2 near x = {x:.4g} m "
                f"(peak ceramic strain {strain:.3g}): the moment-curvature law is past its peak, "
                "outside the range the strain polynomial describes")

    def peak_strain(self, q) -> np.ndarray:
        """Largest |S| in the piezoceramic, shape q.shape[:-1] (kappa is extreme at element ends)."""
        ends = curvature_matrix(np.array([0.0, 1.0])[None, :], self.mesh.lengths[:, None])
        kappa = np.einsum("egi,...ei->...eg", ends, self.assembler.gather(q))
        return np.max(np.abs(kappa) * self.piezo_fibre[:, None], axis=(-2, -1))


def as_model(system_or_model: PiezoBeam | FEModel, elements: int | None = None,
             size: float | None = None) -> FEModel:
    """``system_or_model`` if it is an :class:`FEModel`, else the system meshed with
    ``elements``/``size`` (the paper's mesh by default).

    Raises
    ------
    PiezobeamError
        ``elements`` or ``size`` given with a model (it is meshed already); mesh errors.
    """
    if isinstance(system_or_model, FEModel):
        if elements is not None or size is not None:
            raise PiezobeamError("elements and size apply to a system; this FE model is meshed already "
                                 f"({system_or_model.mesh.n_elements} elements)")
        return system_or_model
    return FEModel.from_system(system_or_model, elements=elements, size=size)


def _horner(c: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """sum_n c[..., e, n] kappa[..., e, g]^n."""
    out = c[..., -1:] + np.zeros_like(kappa)
    for n in range(c.shape[-1] - 2, -1, -1):
        out = out * kappa + c[..., n : n + 1]
    return out
