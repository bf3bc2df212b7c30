"""The single-mode equation (26), generalised to every term one shape function keeps.

    m p'' + d p' + c p + q p^2 + eps1 p^3 + mu2 p^2 p' + mu3 p'^3
        = (f + h p + g p^2) U(t) + fe U(t)^2,                 U(t) = U0 cos(Omega t)

With mass-normalised shape functions m = 1 and c = omega_k^2; d = alpha m + beta c (eq. 28).
mu2 and mu3 are the non-linear material damping (docs/damping.md), fe electrostriction
(docs/electrostriction.md); all three default to zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .._frequency import keyword_arguments, to_omega
from ..errors import PiezobeamError
from .balance import damping_of

__all__ = ["SingleModeOscillator"]


@dataclass(frozen=True)
class SingleModeOscillator:
    """Coefficients of the single-mode equation (26), SI units of the modal coordinate p.

    Parameters
    ----------
    m : float
        Modal mass, > 0.
    d : float
        Modal damping, >= 0 (eq. 28: d = alpha m + beta c).
    c : float
        Linear modal stiffness, > 0.
    eps1 : float
        Cubic stiffness coefficient epsilon_1 (from E_c^(2)).
    f : float
        Linear forcing per volt (from gamma_0).
    g : float, default 0
        Parametric quadratic coefficient: the voltage term g p^2 U (from gamma_2).
    q : float, default 0
        Quadratic stiffness coefficient (from E_c^(1); zero for a symmetric layout).
    h : float, default 0
        Parametric linear coefficient: the voltage term h p U (from gamma_1).
    mu2 : float, default 0
        Non-linear damping mu2 p^2 p' (from the strain damping zeta_2), >= 0.
    mu3 : float, default 0
        Non-linear damping mu3 p'^3 (from the rate damping zeta_3), >= 0.
    fe : float, default 0
        Electrostrictive forcing per volt squared: the term fe U^2 (from M_31).

    Examples
    --------
    A Duffing oscillator, omega_0 = 1 rad/s:

    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    >>> round(osc.natural_omega, 6)
    1.0
    """

    m: float
    d: float
    c: float
    eps1: float
    f: float
    g: float = 0.0
    q: float = 0.0
    h: float = 0.0
    mu2: float = 0.0
    mu3: float = 0.0
    fe: float = 0.0

    def __post_init__(self):
        for fld in fields(self):
            value = getattr(self, fld.name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise PiezobeamError(f"oscillator.{fld.name}: expected a number, got {value!r}") from None
            if not math.isfinite(value):
                raise PiezobeamError(f"oscillator.{fld.name}: expected a finite number, got {value!r}")
            object.__setattr__(self, fld.name, value)
        if self.m <= 0:
            raise PiezobeamError(f"oscillator.m: modal mass must be positive, got {self.m!r}")
        if self.c <= 0:
            raise PiezobeamError(f"oscillator.c: linear stiffness must be positive, got {self.c!r}")
        for name in ("d", "mu2", "mu3"):
            if getattr(self, name) < 0:
                raise PiezobeamError(f"oscillator.{name}: damping must not be negative, got {getattr(self, name)!r}")

    @classmethod
    def from_model(cls, rom, mode: int = 0) -> SingleModeOscillator:
        """The diagonal single-mode coefficients of shape function ``mode`` of a ReducedModel.

        Parameters
        ----------
        rom : piezobeam.rom.ReducedModel
            The n-mode model, eq. (25).
        mode : int, default 0
            0-based index of the shape function within ``rom``.

        Returns
        -------
        SingleModeOscillator
            m = M[k,k], d = D[k,k], c = K[k,k], eps1 = K3[k,k,k,k], f = F[k],
            g = G2[k,k,k], q = K2[k,k,k], h = G1[k,k], mu2 = C2[k,k,k,k], mu3 = C3[k,k,k,k],
            fe = F_E[k]; all coupling to other modes dropped.
        """
        n = rom.n
        if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or not 0 <= mode < n:
            raise PiezobeamError(f"mode index {mode!r} out of range: the model has {n} shape function(s)")
        k = int(mode)
        if getattr(rom, "inertia", None) is not None:
            raise PiezobeamError("geometry = \"inextensible\": eq. (26) has no longitudinal inertia terms "
                                 "(p^2 p'', p p'^2); use the multi-harmonic balance (piezobeam.mhb; "
                                 "--modes N on the command line)")
        return cls(
            m=float(rom.mass[k, k]),
            d=float(rom.damping[k, k]),
            c=float(rom.stiffness[k, k]),
            eps1=float(rom.cubic[k, k, k, k]),
            f=float(rom.forcing[k]),
            g=float(rom.parametric_quadratic[k, k, k]),
            q=float(rom.quadratic[k, k, k]),
            h=float(rom.parametric_linear[k, k]),
            mu2=float(rom.damping_displacement[k, k, k, k]),
            mu3=float(rom.damping_rate[k, k, k, k]),
            fe=float(rom.forcing_quadratic[k]),
        )

    @property
    def has_nonlinear_damping(self) -> bool:
        return self.mu2 != 0.0 or self.mu3 != 0.0

    def damping_at(self, amplitude, *, omega):
        """Equivalent viscous damping of the first harmonic, d + mu2 A^2 / 4 + 3/4 mu3 Omega^2 A^2.

        The first harmonic of mu2 p^2 p' + mu3 p'^3 under p = A cos(Omega t - phi) is
        (mu2 A^2 / 4 + 3/4 mu3 Omega^2 A^2) p' (docs/damping.md).

        Parameters
        ----------
        amplitude, omega : array_like, broadcastable
            A (units of p) and Omega (rad/s).

        Returns
        -------
        ndarray
            Modal damping, units of d.
        """
        w = np.asarray(omega, float)
        return damping_of(self, np.asarray(amplitude, float) ** 2, omega_squared=w * w)[0]

    def dissipated_per_cycle(self, amplitude, *, omega):
        """Energy the damping takes out per period on p = A cos(Omega t), J (generalised).

        W = pi Omega A^2 d_eq with d_eq = :meth:`damping_at`: pi d Omega A^2 + pi/4 mu2 Omega A^4
        + 3 pi/4 mu3 Omega^3 A^4, the closed form of the cycle integral of (d + mu2 p^2
        + mu3 p'^2) p'^2.
        """
        A, w = np.asarray(amplitude, float), np.asarray(omega, float)
        return np.pi * w * A * A * self.damping_at(A, omega=w)

    @property
    def natural_omega(self) -> float:
        """Linear undamped natural circular frequency omega_0 = sqrt(c/m), rad/s."""
        return math.sqrt(self.c / self.m)

    @property
    def natural_frequency_hz(self) -> float:
        """omega_0 / 2 pi, Hz."""
        return self.natural_omega / (2 * math.pi)

    @property
    def natural_frequency(self) -> float:
        """Alias of :attr:`natural_omega` (rad/s), kept for existing callers."""
        return self.natural_omega

    @keyword_arguments()
    def linear_amplitude(self, *, omega=None, frequency_hz=None, voltage):
        """Amplitude of the linear model (eps1 = g = q = h = 0), |f U0| / |c - m Omega^2 + i d Omega|.

        Parameters
        ----------
        omega, frequency_hz : array_like, keyword
            Omega in rad/s, or Omega / 2 pi in Hz (exactly one).
        voltage : array_like, keyword
            U0 in V, broadcast against the frequency.

        Returns
        -------
        ndarray
            A in units of p; inf at an undamped resonance.
        """
        omega = np.asarray(to_omega(omega, frequency_hz), dtype=float)
        voltage = np.asarray(voltage, dtype=float)
        with np.errstate(divide="ignore"):
            return np.abs(self.f * voltage) / np.hypot(self.c - self.m * omega**2, self.d * omega)

    def rhs(self, t, y, omega, voltage):
        """First-order form of eq. (26) for time integrators: y = (p, p'), returns (p', p'')."""
        p, v = y[0], y[1]
        u = voltage * math.cos(omega * t)
        force = (self.f + self.h * p + self.g * p * p) * u + self.fe * u * u
        damping = (self.d + self.mu2 * p * p + self.mu3 * v * v) * v
        acc = (force - damping - self.c * p - self.q * p * p - self.eps1 * p**3) / self.m
        return [v, acc]
