"""Linear electrical admittance of the rod, its resonance and anti-resonance.

From the Ritz model (modal coordinates, M = I): q_k = theta_k U / (omega_k^2 - omega^2 +
i omega d_k) and Q = C0 U + theta . q, so

    Y(omega) = I / U = i omega [C0 + C_res + sum_k theta_k^2 / (omega_k^2 - omega^2 + i omega d_k)],

theta = dQ/dq (equal to the modal force per volt).  C_res = C_static - C0 - sum theta_k^2 /
omega_k^2 adds the static share of the modes left out, so that Y is exact at omega = 0: the rod
is free to expand unless both ends are fixed, so C_static = C^T (free) or C0 (clamped).
The resonance fr is the first coupled mode; the anti-resonance fa is the zero of Y between it
and the next coupled mode (undamped).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import brentq

from ..errors import SolverError
from ..results import ResultMixin, Status, json_value, new_axes
from .ritz import rod_ritz

__all__ = ["Admittance", "admittance", "ieee_k33", "ieee_k31"]


def ieee_k33(fr, fa):
    """k33 of a length-extensional bar with end electrodes (IEEE Std 176):
    k33^2 = (pi/2)(fr/fa) tan((pi/2)(fa - fr)/fa)."""
    return np.sqrt(np.pi / 2 * fr / fa * np.tan(np.pi / 2 * (fa - fr) / fa))


def ieee_k31(fr, fa):
    """k31 of a side-electroded bar (IEEE Std 176):
    k31^2 / (1 - k31^2) = (pi/2)(fa/fr) tan((pi/2)(fa - fr)/fr)."""
    r = np.pi / 2 * fa / fr * np.tan(np.pi / 2 * (fa - fr) / fr)
    return np.sqrt(r / (1 + r))


@dataclass(frozen=True, eq=False)
class Admittance(ResultMixin):
    """Linear admittance Y(f) of a rod and its first resonance / anti-resonance.

    Attributes
    ----------
    frequency_hz : ndarray, shape (F,)
    admittance_s : ndarray of complex, shape (F,)
        Y = I/U, S.
    resonance_hz, antiresonance_hz : float
        fr, fa (undamped model).
    coupling_ieee : float
        k33 (end electrodes) or k31 (side electrodes) from fr, fa by the IEEE formula.
    coupling_material : float
        The same from the material data, |d| / sqrt(s^E eps^T).
    capacitance_f : float
        Static capacitance C_static, F.
    modes : int
    success : bool
    message : str
    nfev : int
        Evaluations of the undamped admittance by the root search for fa (also as ``counters``).
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when the root search for fa failed (property).
    """

    frequency_hz: np.ndarray
    admittance_s: np.ndarray
    resonance_hz: float
    antiresonance_hz: float
    coupling_ieee: float
    coupling_material: float
    capacitance_f: float
    modes: int
    success: bool = True
    message: str = ""
    nfev: int = 0

    _counters: ClassVar[tuple[str, ...]] = ("nfev",)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (docs/rod.md, ``rod admittance --json``)."""
        return json_value({"frequency_hz": self.frequency_hz,
                           "admittance_abs_s": np.abs(self.admittance_s),
                           "admittance_phase_deg": np.degrees(np.angle(self.admittance_s)),
                           "resonance_hz": self.resonance_hz, "antiresonance_hz": self.antiresonance_hz,
                           "coupling_ieee": self.coupling_ieee, "coupling_material": self.coupling_material,
                           "capacitance_f": self.capacitance_f, "modes": self.modes,
                           **self._core(), **self.counters})

    def plot(self, ax: Any = None) -> Any:
        """|Y| over frequency (log scale) with fr and fa marked; returns the Axes."""
        ax = new_axes(ax)
        ax.semilogy(self.frequency_hz / 1e3, np.abs(self.admittance_s))
        for f, style in ((self.resonance_hz, "--"), (self.antiresonance_hz, ":")):
            ax.axvline(f / 1e3, color="k", ls=style, lw=0.8)
        ax.set_xlabel("frequency (kHz)")
        ax.set_ylabel("|Y| (S)")
        return ax


class _ModalAdmittance:
    def __init__(self, rod, model):
        self.theta = model.coupling
        self.omega2 = np.diag(model.stiffness).copy()
        self.d = np.diag(model.damping).copy()
        both_fixed = rod.left == "fixed" and rod.right == "fixed"
        self.c_static = rod.capacitance_clamped if both_fixed else rod.capacitance_free
        self.c0 = rod.capacitance_clamped
        self.c_res = self.c_static - self.c0 - np.sum(self.theta**2 / self.omega2)

    def capacitance(self, omega, damped=True):
        omega = np.asarray(omega, dtype=float)[..., None]
        den = self.omega2 - omega**2 + (1j * omega * self.d if damped else 0.0)
        return self.c0 + self.c_res + np.sum(self.theta**2 / den, axis=-1)


def admittance(rod, *, band_hz=None, points=801, modes=6) -> Admittance:
    """Linear admittance of ``rod`` over a band, with its resonance and anti-resonance.

    Parameters
    ----------
    rod : Rod
    band_hz : (float, float), optional
        Frequency band, Hz (default: 0.8 fr to 1.2 fa).
    points : int
        Number of frequencies.
    modes : int
        Ritz modes.

    Returns
    -------
    Admittance
    """
    model = rod_ritz(rod, n=modes)
    ma = _ModalAdmittance(rod, model)
    coupled = np.flatnonzero(np.abs(ma.theta) > 1e-9 * np.max(np.abs(ma.theta), initial=0.0))
    if len(coupled) < 2:
        raise SolverError("rod admittance: fewer than two electrically coupled modes "
                          "(both ends fixed with end electrodes couple none); raise modes")
    w1, w2 = np.sqrt(ma.omega2[coupled[:2]])
    span = w2 - w1
    fa_omega, search = brentq(lambda w: ma.capacitance(w, damped=False).real,
                              w1 + 1e-9 * span, w2 - 1e-9 * span, xtol=1e-12 * w1, full_output=True, disp=False)
    fr, fa = w1 / (2 * np.pi), fa_omega / (2 * np.pi)
    lo, hi = band_hz if band_hz is not None else (0.8 * fr, 1.2 * fa)
    f = np.linspace(lo, hi, points)
    Y = 1j * 2 * np.pi * f * ma.capacitance(2 * np.pi * f)
    k_ieee = ieee_k33(fr, fa) if rod.electrodes == "ends" else ieee_k31(fr, fa)
    return Admittance(frequency_hz=f, admittance_s=Y, resonance_hz=float(fr),
                      antiresonance_hz=float(fa), coupling_ieee=float(k_ieee),
                      coupling_material=float(rod.coupling), capacitance_f=float(ma.c_static),
                      modes=modes, success=bool(search.converged), nfev=int(search.function_calls),
                      message=f"fr = {fr:.2f} Hz, fa = {fa:.2f} Hz" + ("" if search.converged else f"; {search.flag}"))
