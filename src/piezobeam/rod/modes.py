"""Exact linear modes of the short-circuited rod (U = 0), any support pair.

On the uniform rod u'' + beta^2 u = 0 with omega^2 = beta^2 c_loc / rho, u = a cos(beta x) +
b sin(beta x).  The linear stress at U = 0 is (rod/law.py)

    T = c_loc u' - kappa (u(L) - u(0)),

c_loc = c^D and kappa = e^2/(nu0 L) for end electrodes (the short circuit couples the whole
rod through the uniform D), c_loc = c^E and kappa = 0 for side electrodes.  Each end gives one
row: fixed u = 0; free T = 0; a mass m, m u'' = -/+ A T.  In lambda = beta L the rows read
(k^2 = kappa L / c_loc, mu = m / m_rod)

    free:  lambda u'(x)/beta - k^2 (u(L) - u(0)) = 0,   mass:  -mu lambda^2 u -/+ (that) = 0,

and the eigenvalues are the roots of the 2 x 2 determinant, found by a scan and Brent's method.
Rigid translations (lambda = 0, free or mass-loaded ends) carry no strain and are left out.

Rayleigh-Love (``rod.lateral_inertia``): the kinetic energy of the lateral contraction adds
rho (nu r)^2 u'^2 to the mass form, so (c_loc - rho (nu r)^2 omega^2) u'' + rho omega^2 u = 0
and the elastic part of every end row carries the same factor.  With lambda0 = omega L / v_loc
and eps = (nu r / L)^2: r_c = 1 - eps lambda0^2, lambda = lambda0 / sqrt(r_c), the free row
becomes r_c lambda u'/beta - k^2 (u(L) - u(0)) and the mass row -mu lambda0^2 u -/+ (that).
The scan runs in lambda0 (the frequency); the modes are orthogonal in the Love mass form.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import brentq

from ..errors import SolverError
from ..results import ResultMixin, Status, json_value, new_axes
from .law import RodLaw

__all__ = ["RodModes", "rod_modes", "characteristic_matrix"]


def _wavenumber(lam0, eps):
    """(lambda = beta L, r_c) at lambda0 = omega L / v_loc."""
    rc = 1.0 - eps * lam0**2
    return lam0 / np.sqrt(rc), rc


def characteristic_matrix(lam0, left, right, k2, mu_left=0.0, mu_right=0.0, eps=0.0):
    """The 2 x 2 boundary matrix acting on (a, b) at lambda0 = omega L / v_loc (dimensionless)."""
    lam, rc = _wavenumber(lam0, eps)
    c, s = np.cos(lam), np.sin(lam)
    u0, uL = np.array([1.0, 0.0]), np.array([c, s])
    delta = uL - u0
    t0 = rc * np.array([0.0, lam]) - k2 * delta
    tL = rc * np.array([-lam * s, lam * c]) - k2 * delta
    rows = []
    for kind, u, t, mu, sign in ((left, u0, t0, mu_left, -1.0), (right, uL, tL, mu_right, 1.0)):
        if kind == "fixed":
            rows.append(u)
        elif kind == "free":
            rows.append(t)
        else:
            rows.append(-mu * lam0**2 * u + sign * t)
    return np.array(rows)


@dataclass(frozen=True, eq=False)
class RodModes(ResultMixin):
    """Mass-normalised exact modes phi_k(x) = a_k cos(beta_k x) + b_k sin(beta_k x).

    Attributes
    ----------
    lam : ndarray, shape (n,)
        lambda_k = beta_k L.
    frequency_hz : ndarray, shape (n,)
        Natural frequencies (short circuit), Hz.
    a, b : ndarray, shape (n,)
        Shape coefficients, m/sqrt(kg) (mass-normalised incl. end masses).
    length : float
    supports : tuple of str
    success : bool
    message : str
    nfev : int
        Determinant evaluations (also as ``counters``).
    status : piezobeam.results.Status
        SUCCESS (property; :func:`rod_modes` raises when it finds fewer roots than asked for).
    """

    lam: np.ndarray
    frequency_hz: np.ndarray
    a: np.ndarray
    b: np.ndarray
    length: float
    supports: tuple
    success: bool = True
    message: str = ""
    nfev: int = 0
    _beta: np.ndarray = field(init=False, repr=False)

    _counters: ClassVar[tuple[str, ...]] = ("nfev",)

    def __post_init__(self):
        object.__setattr__(self, "_beta", self.lam / self.length)
        super().__post_init__()

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    @property
    def n(self) -> int:
        return len(self.lam)

    def shape(self, x):
        """phi_k(x), shape (n, len(x))."""
        bx = np.outer(self._beta, np.atleast_1d(x))
        return self.a[:, None] * np.cos(bx) + self.b[:, None] * np.sin(bx)

    def slope(self, x):
        """phi_k'(x) (the modal strain), shape (n, len(x))."""
        bx = np.outer(self._beta, np.atleast_1d(x))
        return self._beta[:, None] * (-self.a[:, None] * np.sin(bx) + self.b[:, None] * np.cos(bx))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (docs/rod.md, ``rod modes --json``)."""
        return json_value({"supports": list(self.supports), "lambda": self.lam,
                           "frequency_hz": self.frequency_hz, **self._core(), **self.counters})

    def plot(self, ax: Any = None) -> Any:
        """Mode shapes over the length; returns the Axes."""
        ax = new_axes(ax)
        x = np.linspace(0.0, self.length, 201)
        for k, phi in enumerate(self.shape(x)):
            ax.plot(x * 1e3, phi / np.max(np.abs(phi)), label=f"{self.frequency_hz[k] / 1e3:.3f} kHz")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("phi / max|phi|")
        ax.legend()
        return ax


def rod_modes(rod, n=4) -> RodModes:
    """The first ``n`` elastic modes of the short-circuited rod.

    Parameters
    ----------
    rod : Rod
    n : int
        Number of modes (rigid translations excluded).

    Returns
    -------
    RodModes

    Examples
    --------
    >>> from piezobeam.rod import preset
    >>> modes = rod_modes(preset("pic181-rod"), n=2)
    >>> modes.n
    2
    """
    if n < 1:
        raise SolverError("rod modes: n must be at least 1")
    law = RodLaw.of(rod)
    k2 = law.nonlocal_coefficient * rod.length / law.stiffness_local
    mu = (rod.left_mass / rod.mass, rod.right_mass / rod.mass)
    eps = rod.love_length_squared / rod.length**2
    cutoff = 1.0 / np.sqrt(eps) if eps > 0 else np.inf
    count = [0]

    def det(lam0):
        count[0] += 1
        return np.linalg.det(characteristic_matrix(lam0, rod.left, rod.right, k2, *mu, eps))

    roots: list[float] = []
    lo, step = 1e-6, np.pi / 64
    f_lo = det(lo)
    while len(roots) < n:
        hi = lo + step
        f_hi = det(hi)
        if f_lo == 0.0:
            roots.append(lo)
        elif f_lo * f_hi < 0:
            roots.append(brentq(det, lo, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps))
        lo, f_lo = hi, f_hi
        if lo > 4 * np.pi * (n + 2):
            raise SolverError(f"rod modes: found only {len(roots)} of {n} roots")
        if lo + step >= 0.9 * cutoff and len(roots) < n:
            raise SolverError(f"rod modes: only {len(roots)} of {n} modes lie below the Rayleigh-Love "
                              "validity limit (the rod is too thick for so many modes); ask for fewer")
    lam0 = np.array(roots)
    lam = _wavenumber(lam0, eps)[0]
    a, b = _shapes(rod, lam0, k2, mu, eps)
    c = np.sqrt(law.stiffness_local / rod.density)
    return RodModes(lam=lam, frequency_hz=lam0 * c / (2 * np.pi * rod.length), a=a, b=b,
                    length=rod.length, supports=(rod.left, rod.right), nfev=count[0],
                    message=f"{n} modes")


def _shapes(rod, lam0, k2, mu, eps):
    a, b = np.empty_like(lam0), np.empty_like(lam0)
    L, rhoA = rod.length, rod.density * rod.area
    for k, l0 in enumerate(lam0):
        M = characteristic_matrix(l0, rod.left, rod.right, k2, *mu, eps)
        r = M[np.argmax(np.linalg.norm(M, axis=1))]
        ak, bk = r[1], -r[0]
        l = _wavenumber(l0, eps)[0]
        beta = l / L
        s2 = np.sin(2 * l) / (4 * beta)
        integral = ak**2 * (L / 2 + s2) + bk**2 * (L / 2 - s2) + ak * bk * np.sin(l) ** 2 / beta
        slope2 = beta**2 * (ak**2 * (L / 2 - s2) + bk**2 * (L / 2 + s2) - ak * bk * np.sin(l) ** 2 / beta)
        integral += eps * L**2 * slope2
        u0, uL = ak, ak * np.cos(l) + bk * np.sin(l)
        norm = np.sqrt(rhoA * integral + rod.left_mass * u0**2 + rod.right_mass * uL**2)
        ref = next((v for v in (uL - u0, uL, bk) if abs(v) > 1e-9 * (abs(ak) + abs(bk))), 1.0)
        sign = 1.0 if ref >= 0 else -1.0
        a[k], b[k] = sign * ak / norm, sign * bk / norm
    return a, b
