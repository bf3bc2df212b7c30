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

from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from .._frequency import keyword_arguments, to_hz
from ..errors import ParameterError
from ..results import ResultMixin, Status, json_value, new_axes

__all__ = ["Spectrum", "periodic_state", "linear_electrostrictive_response", "RivalCoefficient",
           "rival_coefficient", "with_electrostriction"]


def with_electrostriction(system, coefficient: float):
    """``system`` with M_31 = ``coefficient`` (m^2/V^2) in every piezoelectric material."""
    mats = [replace(m, electrostriction_31=float(coefficient)) for m in system.materials if m.is_piezoelectric]
    return system.with_materials(*mats)


@dataclass(frozen=True, eq=False)
class Spectrum(ResultMixin):
    """A periodic steady state of the Ritz model, by multi-harmonic balance.

    Follows the result protocol (:mod:`piezobeam.results`): frozen, read-only arrays,
    ``status``, ``counters`` (``iterations``), ``to_dict()`` and ``plot(ax=None)``.

    Attributes
    ----------
    frequency_hz, voltage : float
        Omega / 2 pi (Hz) and U0 (V).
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
    status : piezobeam.results.Status
        SUCCESS; DIVERGED when the residual left the finite numbers, else NOT_CONVERGED
        (property).
    phase : ndarray, shape (H + 1,)
        arg phasors[k], rad: w = mean + sum_k harmonics[k] cos(k Omega t + phase[k]), the
        convention of :class:`piezobeam.records.RecordHarmonics` (0 for the mean; property).
    """

    frequency_hz: float
    voltage: float
    harmonics: np.ndarray
    phasors: np.ndarray
    success: bool
    message: str
    iterations: int
    residual: float

    _counters: ClassVar[tuple[str, ...]] = ("iterations",)

    @property
    def status(self) -> Status:
        """How the balance ended (:class:`piezobeam.results.Status`)."""
        return Status.of(self.success, Status.NOT_CONVERGED if np.isfinite(self.residual) else Status.DIVERGED)

    @property
    def phase(self) -> np.ndarray:
        out = np.angle(self.phasors)
        out[0] = 0.0
        out.setflags(write=False)
        return out

    def to_dict(self) -> dict[str, Any]:
        """``frequency_hz``, ``voltage``, ``harmonics_m``, ``phase_rad``, ``success``,
        ``status``, ``message``, ``iterations``, ``residual`` (docs/json.md)."""
        return json_value({"frequency_hz": self.frequency_hz, "voltage": self.voltage,
                           "harmonics_m": self.harmonics, "phase_rad": self.phase,
                           "success": self.success, "status": self.status, "message": self.message,
                           "iterations": self.iterations, "residual": self.residual})

    def plot(self, ax: Any = None) -> Any:
        """Harmonic amplitudes |w_k| (k = 0..H, 0: |mean|) at the point on a log scale;
        returns the Axes."""
        ax = new_axes(ax)
        k = np.arange(self.harmonics.size)
        a = np.abs(self.harmonics) * 1e3
        floor = max(float(a.max(initial=0.0)) * 1e-12, 1e-300)
        ax.vlines(k, floor, np.maximum(a, floor), color="C0", lw=3)
        ax.set_yscale("log")
        ax.set_xticks(k, ["mean"] + [f"{i}Ω" for i in k[1:]])
        ax.set_xlabel("harmonic")
        ax.set_ylabel("harmonic amplitude of w (mm)")
        ax.set_title(f"{self.frequency_hz:.6g} Hz, U0 = {self.voltage:g} V"
                     + ("" if self.success else " (not converged)"))
        return ax


def _whole(name: str, value) -> int:
    try:
        ok = int(value) == value and int(value) >= 1
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ParameterError(name, f"expected a whole number >= 1, got {value!r}")
    return int(value)


def _positive_hz(omega, frequency_hz) -> float:
    name = "omega" if omega is not None else "frequency_hz"
    f = to_hz(omega, frequency_hz)
    if np.ndim(f) != 0:
        raise ParameterError(name, "expected one excitation frequency, got an array")
    if not f > 0:
        raise ParameterError(name, f"the excitation frequency must be positive, got {f!r} Hz")
    return float(f)


@keyword_arguments()
def periodic_state(model, *, frequency_hz: float | None = None, omega: float | None = None, voltage: float,
                   harmonics: int = 4, voltage_steps: int = 8, tol: float = 1e-12, max_iter: int = 40) -> Spectrum:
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
    frequency_hz : float, keyword
        Omega / 2 pi, Hz (> 0); or give ``omega``.
    omega : float, keyword
        Omega, rad/s (instead of ``frequency_hz``).
    voltage : float, keyword
        U0, V.
    harmonics : int
        H >= 1.
    voltage_steps : int
        Number of voltage steps (>= 1).

    Returns
    -------
    Spectrum
    """
    from ..mhb import Balance

    frequency_hz = _positive_hz(omega, frequency_hz)
    harmonics, voltage_steps, max_iter = (_whole(name, value) for name, value in (
        ("harmonics", harmonics), ("voltage_steps", voltage_steps), ("max_iter", max_iter)))
    bal = Balance(model, harmonics)
    omega = 2 * np.pi * frequency_hz
    x = None
    total, res = 0, np.inf
    for u in np.linspace(voltage / voltage_steps, voltage, voltage_steps):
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
    ph = np.concatenate([[c[0]], c[1::2] - 1j * c[2::2]])
    amp = np.abs(ph)
    amp[0] = c[0]  # the mean, signed
    ok = bool(res <= tol * 1e3)
    return Spectrum(frequency_hz, float(voltage), amp, ph, ok,
                    "converged" if ok else f"residual {res:.2e} after {total} iterations", total, float(res))


@keyword_arguments(positional=2)
def linear_electrostrictive_response(rom, point, *, frequency_hz: float | None = None, omega: float | None = None,
                                     voltage: float):
    """Mean and 2 Omega amplitude of w(point) driven by U^2 F_E alone, linear closed form.

    Parameters
    ----------
    rom : ReducedModel
    point : float
        x, m.
    frequency_hz, omega : float, keyword
        Omega / 2 pi (Hz) or Omega (rad/s), one of the two.
    voltage : float, keyword
        U0, V.

    Returns
    -------
    mean, second : float
        w_0 (signed) and |w_2|, m.
    """
    phi = np.asarray(rom.shape_values(np.array([float(point)])))[:, 0]
    f = rom.forcing_quadratic * voltage**2 / 2
    w = 2 * np.pi * to_hz(omega, frequency_hz)
    p0 = np.linalg.solve(rom.stiffness, f)
    p2 = np.linalg.solve(rom.stiffness - 4 * w * w * rom.mass + 2j * w * rom.damping, f)
    return float(phi @ p0), float(abs(phi @ p2))


@dataclass(frozen=True, eq=False)
class RivalCoefficient(ResultMixin):
    """The electrostrictive coefficients at which 2 Omega equals 3 Omega.

    Follows the result protocol (:mod:`piezobeam.results`): frozen, read-only arrays,
    ``status``, ``counters`` (``evaluations``, ``iterations``), ``to_dict()`` and
    ``plot(ax=None)``.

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
    iterations : int
        Newton iterations of those balances.
    check_errors : ndarray, shape (2,)
        |w_2 / w_3 - 1| of the balance solved at each coefficient (NaN where none).
    second_phasor, second_slope : complex
        The 2 Omega phasor of w without electrostriction (m) and its derivative in M_31
        (m per m^2/V^2): |w_2|(M_31) = |second_phasor + second_slope M_31|.
    balances_converged : bool
        Whether the three probing balances converged.
    status : piezobeam.results.Status
        SUCCESS; NO_SOLUTION when |w_2| cannot reach |w_3| (no real coefficient), else
        NOT_CONVERGED (a balance or a check failed; property).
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
    iterations: int = 0
    check_errors: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    second_phasor: complex = complex("nan")
    second_slope: complex = complex("nan")
    balances_converged: bool = True

    _counters: ClassVar[tuple[str, ...]] = ("evaluations", "iterations")

    @property
    def status(self) -> Status:
        """How the search ended (:class:`piezobeam.results.Status`)."""
        if self.success:
            return Status.SUCCESS
        if self.balances_converged and not np.isfinite(self.coefficients).any():
            return Status.NO_SOLUTION
        return Status.NOT_CONVERGED

    def second_harmonic(self, coefficient) -> Any:
        """|w_2| (m) at M_31 = ``coefficient`` (m^2/V^2, float or array) by the affine law."""
        return np.abs(self.second_phasor + self.second_slope * np.asarray(coefficient, dtype=float))

    def to_dict(self) -> dict[str, Any]:
        """``coefficients_m2_per_V2``, ``second_without_m``, ``third_without_m``,
        ``second_per_coefficient``, ``frequency_hz``, ``voltage``, ``success``, ``status``,
        ``message``, ``evaluations``, ``iterations``, ``check_errors`` (docs/json.md)."""
        return json_value({"coefficients_m2_per_V2": self.coefficients,
                           "second_without_m": self.second_without, "third_without_m": self.third_without,
                           "second_per_coefficient": self.second_per_coefficient,
                           "frequency_hz": self.frequency_hz, "voltage": self.voltage,
                           "success": self.success, "status": self.status, "message": self.message,
                           "evaluations": self.evaluations, "iterations": self.iterations,
                           "check_errors": self.check_errors})

    def plot(self, ax: Any = None) -> Any:
        """|w_2| against M_31 by the affine law, the |w_3| level and the coefficients where
        they meet; returns the Axes."""
        ax = new_axes(ax)
        roots = self.coefficients[np.isfinite(self.coefficients)]
        reach = 2.0 * self.third_without / self.second_per_coefficient if self.second_per_coefficient > 0 else 1.0
        span = 1.5 * float(np.abs(roots).max()) if roots.size else reach
        m = np.linspace(-span, span, 401)
        ax.plot(m, self.second_harmonic(m) * 1e3, color="C0", label="|w_2| (2Ω)")
        ax.axhline(self.third_without * 1e3, color="C1", ls="--", label="|w_3| (3Ω) without")
        if roots.size:
            ax.plot(roots, self.second_harmonic(roots) * 1e3, "o", mfc="none", color="k", label="2Ω = 3Ω")
        ax.set_yscale("log")
        ax.set_xlabel("M_31 (m²/V²)")
        ax.set_ylabel("harmonic amplitude of w (mm)")
        ax.set_title(f"{self.frequency_hz:.6g} Hz, U0 = {self.voltage:g} V" + ("" if self.success else
                                                                               f" ({self.status.value})"))
        ax.legend(fontsize="small")
        return ax


@keyword_arguments()
def rival_coefficient(system, *, frequency_hz: float | None = None, omega: float | None = None, voltage: float,
                      modes=(0, 1), point=None, harmonics: int = 4, probe: float = 1e-17) -> RivalCoefficient:
    """M_31 for which the 2 Omega amplitude at the point equals the 3 Omega amplitude.

    The 2 Omega phasor is affine in M_31 at fixed amplitude of the fundamental (the U^2
    term adds linearly to the E_c^(1) and gamma_1 contributions); it is measured at
    M_31 = 0 and +/- ``probe`` by :func:`periodic_state`, the roots of |c + b M| = |w_3|
    solved in closed form, and each root checked by one more balance.

    Parameters
    ----------
    system : PiezoBeam
    frequency_hz, omega : float, keyword
        Omega / 2 pi (Hz) or Omega (rad/s), one of the two.
    voltage : float, keyword
        U0, V.
    modes : sequence of int
        Shape functions of the Ritz model.
    point : float, optional
        x, m; default ``system.default_point``.
    probe : float
        |M_31| of the probing balances, m^2/V^2 (> 0).

    Returns
    -------
    RivalCoefficient
    """
    from ..mhb.models.ritz import ritz_model
    from . import reduced_model

    f = _positive_hz(omega, frequency_hz)
    if not probe > 0:
        raise ParameterError("probe", f"rival_coefficient: expected a positive M_31, got {probe!r}")
    x = system.default_point if point is None else float(point)
    spectra: list[Spectrum] = []

    def second(m):
        rom = reduced_model(with_electrostriction(system, m), modes=tuple(modes))
        spectra.append(periodic_state(ritz_model(rom, point=x), frequency_hz=f, voltage=voltage,
                                      harmonics=harmonics))
        return spectra[-1], complex(spectra[-1].phasors[2])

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
        roots[:] = np.sort([(-b - np.sqrt(disc)) / (2 * a), (-b + np.sqrt(disc)) / (2 * a)])
    checks = np.full(2, np.nan)
    for i in np.flatnonzero(np.isfinite(roots)):
        s, _ = second(float(roots[i]))
        checks[i] = abs(s.harmonics[2] / s.harmonics[3] - 1.0)
    probed = all(s.success for s in (s0, sp, sm))
    found = bool(np.isfinite(checks).any())
    ok = probed and found and float(np.nanmax(checks)) < 1e-2
    if ok:
        msg = f"2 Omega = 3 Omega within {np.nanmax(checks):.1e} at both coefficients"
    elif not probed:
        msg = "a probing balance did not converge: " + next(s.message for s in (s0, sp, sm) if not s.success)
    elif not found:
        msg = "no coefficient found: |w_2| does not reach |w_3| for any real M_31"
    else:
        msg = f"the balance at a coefficient misses 2 Omega = 3 Omega by {np.nanmax(checks):.1e}"
    return RivalCoefficient(roots, float(s0.harmonics[2]), third, float(abs(slope)), f, float(voltage), ok, msg,
                            len(spectra), sum(s.iterations for s in spectra), checks, z0, slope, probed)
