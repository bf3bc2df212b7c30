"""The rod's constitutive law with the electric boundary-value problem solved: one home.

Enthalpy density (eq. 8 written for the active effect, S the axial strain, E the field):

    H(S, E) = W(S) - g(S) E - nu0 E^2 / 2,
    W(S) = c S^2/2 + c1 S^3/3 + c2 S^4/4,   g(S) = e S + gamma1 S^2/2 + gamma2 S^3/3,

with c = 1/s^E, c1 = E_c^(1), c2 = E_c^(2), e = gamma0 = c d, gamma1 = c d1 + c1 d,
gamma2 = c d2 + c2 d + c1 d1, nu0 = eps^T - c d^2 (eq. 9).  T = dH/dS = W'(S) - g'(S) E and
D = -dH/dE = g(S) + nu0 E.

End electrodes (33-effect).  With no free charge inside, Gauss's law dD/dx = 0 makes D
uniform along the rod; the field follows from the strain, E(x) = (D - g(S(x))) / nu0, and the
voltage fixes D:  integral of E over the length = U  =>  D = (nu0 U + integral g dx) / L.  The
field is non-uniform whenever the strain is.  Side electrodes (31-effect): the electrodes are
equipotential over the length, E = U / thickness everywhere, and D varies with x.

Either way the axial stress is T(x) = W'(S) - g'(S) E(x); the generalised force of a Ritz
coordinate is A * integral T phi' dx (the envelope theorem: E is stationary, so eliminating it
does not change dH/dS).  The charge on an electrode is A D (ends) or width * integral D dx
(sides).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RodLaw"]


@dataclass(frozen=True)
class RodLaw:
    """Coefficients of the law for one rod; evaluates stress, field and charge at strain samples.

    Strain samples are arrays ``S`` of shape (N, m): N states, m quadrature points x_i with
    weights ``w`` (m,) that integrate over 0..L.
    """

    c: float
    c1: float
    c2: float
    e: float
    gamma1: float
    gamma2: float
    nu0: float
    ends: bool
    length: float
    area: float
    gap: float
    electrode_width: float

    @classmethod
    def of(cls, rod) -> RodLaw:
        """The law of a :class:`~piezobeam.rod.Rod`."""
        m = rod.material
        c, d = 1.0 / rod.compliance_E, rod.d
        c1, c2 = m.youngs_modulus_1, m.youngs_modulus_2
        return cls(c=c, c1=c1, c2=c2, e=c * d, gamma1=c * m.d_1 + c1 * d,
                   gamma2=c * m.d_2 + c2 * d + c1 * m.d_1, nu0=rod.permittivity_S,
                   ends=rod.electrodes == "ends", length=rod.length, area=rod.area,
                   gap=rod.electrode_gap, electrode_width=rod.width or 0.0)

    @property
    def stiffness_local(self) -> float:
        """c^D = c + e^2/nu0 (ends: open-circuit local modulus) or c^E (sides), Pa."""
        return self.c + self.e**2 / self.nu0 if self.ends else self.c

    @property
    def nonlocal_coefficient(self) -> float:
        """kappa = e^2 / (nu0 L), Pa/m (ends; 0 for sides): the short-circuit coupling term."""
        return self.e**2 / (self.nu0 * self.length) if self.ends else 0.0

    @property
    def charge_per_strain(self) -> float:
        """Linear charge per unit of integral S dx, C/m: A e / L (ends) or width e (sides)."""
        return self.area * self.e / self.length if self.ends else self.electrode_width * self.e

    @property
    def degree(self) -> int:
        """Polynomial degree of T in (S, U): 5 for end electrodes (g g'), 3 for sides."""
        return 5 if self.ends else 3

    # -- polynomials ----------------------------------------------------------------------
    def _w1(self, S):
        return self.c * S + self.c1 * S**2 + self.c2 * S**3

    def _w2(self, S):
        return self.c + 2 * self.c1 * S + 3 * self.c2 * S**2

    def _g(self, S):
        return self.e * S + self.gamma1 * S**2 / 2 + self.gamma2 * S**3 / 3

    def _g1(self, S):
        return self.e + self.gamma1 * S + self.gamma2 * S**2

    def _g2(self, S):
        return self.gamma1 + 2 * self.gamma2 * S

    # -- the electric boundary-value problem ----------------------------------------------
    def displacement(self, S, w, u):
        """Electric displacement D, C/m^2: (N, 1) for end electrodes, (N, m) for sides."""
        u = np.asarray(u, dtype=float).reshape(-1, 1)
        if self.ends:
            return (self.nu0 * u + self._g(S) @ w[:, None]) / self.length
        return self._g(S) + self.nu0 * u / self.gap

    def field(self, S, w, u):
        """Electric field E(x_i), V/m, shape (N, m)."""
        u = np.asarray(u, dtype=float).reshape(-1, 1)
        if self.ends:
            return (self.displacement(S, w, u) - self._g(S)) / self.nu0
        return np.broadcast_to(u / self.gap, S.shape)

    def stress(self, S, w, u):
        """Axial stress T(x_i) = W'(S) - g'(S) E, Pa, shape (N, m)."""
        return self._w1(S) - self._g1(S) * self.field(S, w, u)

    def charge(self, S, w, u):
        """Charge on the positive electrode, C, shape (N,)."""
        D = self.displacement(S, w, u)
        if self.ends:
            return self.area * D[:, 0]
        return self.electrode_width * (D @ w)

    def tangent(self, S, w, u):
        """The tangent of the stress with respect to the strain samples.

        Returns ``a`` (N, m), the local tangent dT/dS at fixed D (ends) or fixed E (sides), and
        ``b`` (N, m) = g'(S) / sqrt(nu0 L) for ends (zeros for sides): the full tangent is
        dT_i / dS_j = a_i delta_ij - b_i b_j w_j (the uniform D couples every point).
        """
        E = self.field(S, w, u)
        a = self._w2(S) - self._g2(S) * E
        if not self.ends:
            return a, np.zeros_like(S)
        g1 = self._g1(S)
        return a + g1**2 / self.nu0, g1 / np.sqrt(self.nu0 * self.length)
