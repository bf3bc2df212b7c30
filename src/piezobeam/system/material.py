"""Non-linear constitutive law of the piezoceramic, eqs. (6)-(12).

One source: the electric enthalpy density H(S, E) of eq. (8), stored as polynomial
coefficients ``h[i, j]`` of ``S**i * E**j``.  Stress ``T = dH/dS`` and electric
displacement ``D = -dH/dE`` (eq. 3) are derivatives of that one polynomial, so the
integrability condition (10) holds by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as P

__all__ = ["Material", "EnthalpyPolynomial", "first_harmonic_damping"]


def first_harmonic_damping(quadratic, cubic):
    """(quadratic / 4, 3 cubic / 4): the first harmonic of quadratic x^2 x' + cubic x'^3 under
    x = A cos(Omega t - phi) is A^2 (quadratic / 4 + 3/4 cubic Omega^2) x' (docs/damping.md).

    The one place this describing function is written, for the material's stress
    zeta_2 S^2 S' + zeta_3 S'^3 (:meth:`Material.loss_factor`) and the modal force
    mu2 p^2 p' + mu3 p'^3 (:func:`piezobeam.hb.balance.damping_law`).  Plain arithmetic, so
    complex steps go through.
    """
    return 0.25 * quadratic, 0.75 * cubic


@dataclass(frozen=True)
class Material:
    """An elastic or piezoelectric material (SI units).

    Parameters
    ----------
    name : str
    density : float
        rho, kg/m^3.
    youngs_modulus : float
        E_c^(0), Pa.
    d31 : float
        d31^(0), m/V.
    youngs_modulus_1, youngs_modulus_2 : float
        E_c^(1), E_c^(2) of eq. (6), Pa (the strain S is dimensionless).
    d31_1, d31_2 : float
        d31^(1), d31^(2) of eq. (7), m/V.
    permittivity_33T : float
        epsilon_33^T, F/m.
    electrostriction_31 : float, default 0
        M_31, m^2/V^2: the free transverse strain quadratic in the field, S = M_31 E_z^2
        (docs/electrostriction.md).  It adds -E0 M_31 S E^2 to the enthalpy (8).
    strain_damping_2 : float, default 0
        zeta_2, Pa s: the damping stress zeta_2 S^2 dS/dt, whose loss factor rises with the
        square of the strain amplitude (docs/damping.md).
    rate_damping_3 : float, default 0
        zeta_3, Pa s^3: the damping stress zeta_3 (dS/dt)^3, cubic in the strain rate.
    """

    name: str
    density: float
    youngs_modulus: float
    d31: float = 0.0
    youngs_modulus_1: float = 0.0
    youngs_modulus_2: float = 0.0
    d31_1: float = 0.0
    d31_2: float = 0.0
    permittivity_33T: float = 0.0
    electrostriction_31: float = 0.0
    strain_damping_2: float = 0.0
    rate_damping_3: float = 0.0

    @property
    def gamma0(self) -> float:
        """gamma_0 = E0 d0, eq. (9)."""
        return self.youngs_modulus * self.d31

    @property
    def gamma1(self) -> float:
        """gamma_1 = E0 d1 + E1 d0, eq. (9)."""
        return self.youngs_modulus * self.d31_1 + self.youngs_modulus_1 * self.d31

    @property
    def gamma2(self) -> float:
        """gamma_2 = E0 d2 + E2 d0 + E1 d1, eq. (9)."""
        return (
            self.youngs_modulus * self.d31_2
            + self.youngs_modulus_2 * self.d31
            + self.youngs_modulus_1 * self.d31_1
        )

    @property
    def nu0(self) -> float:
        """nu_0 = eps33T - d0^2 E0, eq. (9)."""
        return self.permittivity_33T - self.d31**2 * self.youngs_modulus

    @property
    def is_piezoelectric(self) -> bool:
        return self.d31 != 0.0 or self.d31_1 != 0.0 or self.d31_2 != 0.0

    @property
    def has_nonlinear_damping(self) -> bool:
        return self.strain_damping_2 != 0.0 or self.rate_damping_3 != 0.0

    def loss_factor(self, strain_amplitude, *, omega):
        """Loss factor of the non-linear damping stress under S = S_a cos(Omega t).

        eta = W_d / (2 pi W_max), W_max = E0 S_a^2 / 2 and W_d the energy per cycle of
        zeta_2 S^2 S' + zeta_3 S'^3:  eta = Omega S_a^2 (zeta_2 / 4 + 3 zeta_3 Omega^2 / 4) / E0.

        Parameters
        ----------
        strain_amplitude : array_like
            S_a (dimensionless).
        omega : array_like
            Omega, rad/s.

        Returns
        -------
        ndarray
            eta (dimensionless), rising with S_a^2 (docs/damping.md).
        """
        S, w = np.asarray(strain_amplitude, float), np.asarray(omega, float)
        a, b = first_harmonic_damping(self.strain_damping_2, self.rate_damping_3)
        return w * S**2 * (a + b * w**2) / self.youngs_modulus

    def enthalpy(self) -> EnthalpyPolynomial:
        """The enthalpy density (8) of this material, with the electrostrictive term -E0 M_31 S E^2."""
        h = np.zeros((5, 3))
        h[2, 0] = 0.5 * self.youngs_modulus
        h[3, 0] = self.youngs_modulus_1 / 3.0
        h[4, 0] = 0.25 * self.youngs_modulus_2
        h[1, 1] = -self.gamma0
        h[2, 1] = -0.5 * self.gamma1
        h[3, 1] = -self.gamma2 / 3.0
        h[0, 2] = -0.5 * self.nu0
        h[1, 2] = -self.youngs_modulus * self.electrostriction_31
        return EnthalpyPolynomial(h)


@dataclass(frozen=True, eq=False)
class EnthalpyPolynomial:
    """H(S, E) = sum_ij h[i, j] S**i E**j, in J/m^3.

    ``stress`` and ``displacement`` are its derivatives (eq. 3).
    """

    h: np.ndarray

    def __call__(self, S, E):
        return P.polyval2d(S, E, self.h)

    def stress(self, S, E):
        """T = dH/dS, eq. (11)."""
        return P.polyval2d(S, E, P.polyder(self.h, axis=0))

    def displacement(self, S, E):
        """D = -dH/dE, eq. (12) (with S**3 in the last term)."""
        return -P.polyval2d(S, E, P.polyder(self.h, axis=1))
