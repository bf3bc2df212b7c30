"""Electrostriction in the patched beam: how it enters, and how large it must be to be seen.

The enthalpy (8) gains the term of a free strain quadratic in the field, S_free = M_31 E^2:

    H = ... - E0 M_31 S E^2        (h_12 = -E0 M_31),
    T = dH/dS = ... - E0 M_31 E^2,

the blocked stress of that free strain.  In a layer of thickness h_c the field is
E = s U / h_c, and with S = -zeta kappa the term integrates over the section to
H_L = E0 M_31 (U / h_c)^2 I_1 kappa (I_1 = b int zeta dzeta about the neutral axis): a
bending moment Gamma_E U^2 independent of the curvature.  The field sign s is squared
away, so the two layers of a symmetric pair (opposite I_1) cancel exactly; a one-sided or
shifted layout keeps Gamma_E over every segment whose layers are not mirrored.  With
w = sum Phi_k p_k the virtual work of that moment is eq. (25) with a U^2 term,

    M p'' + D p' + K p + ... = U (F + G1 p + G2[p, p]) + U^2 F_E,
    F_E,k = -int Gamma_E Phi_k'' dx,

and one shape function gives m p'' + ... = (f + h p + g p^2) U + f_E U^2.  Under
U = U0 cos(Omega t), U^2 = U0^2 (1 + cos 2 Omega t) / 2: electrostriction drives the mean and
2 Omega directly (not the fundamental at first order, so the single-harmonic balance does not
see it) with the static and 2 Omega linear responses

    p_0 = K^-1 F_E U0^2 / 2,     p_2 = (K - 4 Omega^2 M + 2 i Omega D)^-1 F_E U0^2 / 2

at small amplitude; :func:`periodic_state` finds the full non-linear balance.
:func:`rival_coefficient` finds the M_31 at which 2 Omega equals 3 Omega at the reporting
point (docs/electrostriction.md).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

__all__ = ["Spectrum", "periodic_state", "linear_electrostrictive_response", "RivalCoefficient",
           "rival_coefficient", "with_electrostriction"]


def with_electrostriction(system, coefficient: float):
    """``system`` with M_31 = ``coefficient`` (m^2/V^2) in every piezoelectric material."""
    mats = [replace(m, electrostriction_31=float(coefficient)) for m in system.materials if m.is_piezoelectric]
    return system.with_materials(*mats)


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A periodic steady state of the Ritz model, by multi-harmonic balance.

    Attributes
    ----------
    frequency_hz, voltage : float
    harmonics : ndarray, shape (H + 1,)
        Amplitudes of w at the point of the multiples 0..H of Omega, m (index 0: the mean,
        signed).
    phasors : ndarray of complex, shape (H + 1,)
        w = Re sum_k phasors[k] exp(i k Omega t) (index 0: the mean), m.
    success : bool
    message : str
    iterations : int
        Newton iterations over all voltage steps.
    residual : float
        Final residual norm relative to the forcing's.
    """

    frequency_hz: float
    voltage: float
    harmonics: np.ndarray
    phasors: np.ndarray
    success: bool
    message: str
    iterations: int
    residual: float

    def to_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "voltage": self.voltage,
                "harmonics_m": self.harmonics.tolist(), "success": self.success,
                "message": self.message, "iterations": self.iterations, "residual": self.residual}


def periodic_state(model, *, frequency_hz: float, voltage: float, harmonics: int = 4,
                   voltage_steps: int = 8, tol: float = 1e-12, max_iter: int = 40) -> Spectrum:
    """The periodic state of a steady-state model by Newton on the balance, voltage homotopy.

    The voltage is raised from ``voltage / voltage_steps`` to ``voltage`` in equal steps, each
    Newton-corrected from the previous state (the first from the linear solution); the
    residual (piezobeam.mhb.Balance, exact AFT) is evaluated at the final voltage only, so a
    force quadratic in u is balanced exactly.

    Parameters
    ----------
    model : SteadyModel
        E.g. ``piezobeam.mhb.models.ritz.ritz_model(rom, point=x)``; rate-dependent forces
        (non-linear damping) are balanced by the engine's rate-aware Balance.
    frequency_hz : float
        Omega / 2 pi, Hz.
    voltage : float
        U0, V.
    harmonics : int
        H.

    Returns
    -------
    Spectrum
    """
    from ..mhb import Balance

    bal = Balance(model, int(harmonics))
    omega = 2 * np.pi * float(frequency_hz)
    x = None
    total, res = 0, np.inf
    for u in np.linspace(voltage / voltage_steps, voltage, int(voltage_steps)):
        x = bal.linear_solution(omega=omega, voltage=u) if x is None else x
        scale = np.linalg.norm(bal.residual(np.zeros(bal.size), omega=omega, voltage=u)) or 1.0
        for _ in range(max_iter):
            r = bal.residual(x, omega=omega, voltage=u)
            res = float(np.linalg.norm(r) / scale)
            if res <= tol:
                break
            x = x - np.linalg.solve(bal.jacobian(x, omega=omega, voltage=u), r)
            total += 1
    c = bal.output_coefficients(x)
    amp = np.concatenate([[c[0]], np.hypot(c[1::2], c[2::2])])
    ph = np.concatenate([[c[0]], c[1::2] - 1j * c[2::2]])
    for a in (amp, ph):
        a.setflags(write=False)
    ok = bool(res <= tol * 1e3)
    return Spectrum(float(frequency_hz), float(voltage), amp, ph, ok,
                    "converged" if ok else f"residual {res:.2e} after {total} iterations", total, float(res))


def linear_electrostrictive_response(rom, point, *, frequency_hz: float, voltage: float):
    """Mean and 2 Omega amplitude of w(point) driven by U^2 F_E alone, linear closed form.

    Parameters
    ----------
    rom : ReducedModel
    point : float
        x, m.
    frequency_hz, voltage : float
        Omega / 2 pi (Hz) and U0 (V).

    Returns
    -------
    mean, second : float
        w_0 (signed) and |w_2|, m.
    """
    phi = np.asarray(rom.shape_values(np.array([float(point)])))[:, 0]
    f = rom.forcing_quadratic * voltage**2 / 2
    w = 2 * np.pi * frequency_hz
    p0 = np.linalg.solve(rom.stiffness, f)
    p2 = np.linalg.solve(rom.stiffness - 4 * w * w * rom.mass + 2j * w * rom.damping, f)
    return float(phi @ p0), float(abs(phi @ p2))


@dataclass(frozen=True, eq=False)
class RivalCoefficient:
    """The electrostrictive coefficients at which 2 Omega equals 3 Omega.

    Attributes
    ----------
    coefficients : ndarray, shape (2,)
        M_31 (m^2/V^2) of each sign for which |w_2| = |w_3| at the point (NaN if none
        within the search range).
    second_without, third_without : float
        |w_2| and |w_3| without electrostriction, m.
    second_per_coefficient : float
        d|w_2|/d|M_31| far from the cancellation, m per (m^2/V^2).
    frequency_hz, voltage : float
    success : bool
    message : str
    evaluations : int
        Balances solved.
    """

    coefficients: np.ndarray
    second_without: float
    third_without: float
    second_per_coefficient: float
    frequency_hz: float
    voltage: float
    success: bool
    message: str
    evaluations: int

    def to_dict(self) -> dict:
        return {"coefficients_m2_per_V2": self.coefficients.tolist(),
                "second_without_m": self.second_without, "third_without_m": self.third_without,
                "second_per_coefficient": self.second_per_coefficient,
                "frequency_hz": self.frequency_hz, "voltage": self.voltage,
                "success": self.success, "message": self.message, "evaluations": self.evaluations}


def rival_coefficient(system, *, frequency_hz: float, voltage: float, modes=(0, 1), point=None,
                      harmonics: int = 4, probe: float = 1e-17) -> RivalCoefficient:
    """M_31 for which the 2 Omega amplitude at the point equals the 3 Omega amplitude.

    The 2 Omega phasor is affine in M_31 at fixed amplitude of the fundamental (the U^2
    term adds linearly to the E_c^(1) and gamma_1 contributions); it is measured at
    M_31 = 0 and +/- ``probe`` by :func:`periodic_state`, the roots of |c + b M| = |w_3|
    solved in closed form, and each root checked by one more balance.

    Parameters
    ----------
    system : PiezoBeam
    frequency_hz, voltage : float
        Omega / 2 pi (Hz) and U0 (V).
    modes : sequence of int
        Shape functions of the Ritz model.
    point : float, optional
        x, m; default ``system.default_point``.
    probe : float
        |M_31| of the probing balances, m^2/V^2.

    Returns
    -------
    RivalCoefficient
    """
    from ..mhb.models.ritz import ritz_model
    from . import reduced_model

    x = system.default_point if point is None else float(point)

    def second(m):
        rom = reduced_model(with_electrostriction(system, m), modes=tuple(modes))
        s = periodic_state(ritz_model(rom, point=x), frequency_hz=frequency_hz, voltage=voltage,
                           harmonics=harmonics)
        return s, complex(s.phasors[2])

    s0, z0 = second(0.0)
    sp, zp = second(probe)
    sm, zm = second(-probe)
    slope = (zp - zm) / (2 * probe)
    third = float(s0.harmonics[3])
    # |z0 + slope m| = third: quadratic in m
    a, b, c = abs(slope) ** 2, 2 * np.real(np.conj(z0) * slope), abs(z0) ** 2 - third**2
    disc = b * b - 4 * a * c
    roots = np.full(2, np.nan)
    if a > 0 and disc >= 0:
        r = np.sort([(-b - np.sqrt(disc)) / (2 * a), (-b + np.sqrt(disc)) / (2 * a)])
        roots[:] = r
    evaluations = 3
    checks = []
    for m in roots[np.isfinite(roots)]:
        s, _ = second(float(m))
        evaluations += 1
        checks.append(abs(s.harmonics[2] / s.harmonics[3] - 1.0))
    ok = all(s.success for s in (s0, sp, sm)) and bool(checks) and max(checks) < 1e-2
    msg = (f"2 Omega = 3 Omega within {max(checks):.1e} at both coefficients" if ok
           else "no coefficient found (or a check failed)")
    return RivalCoefficient(roots, float(s0.harmonics[2]), third, float(abs(slope)), float(frequency_hz),
                            float(voltage), ok, msg, evaluations)
