"""Single-harmonic steady states of eq. (26): every positive real root of eq. (31).

:func:`harmonic_balance` is vectorised over any broadcastable Omega and U0 arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._frequency import keyword_arguments, to_omega
from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value
from .balance import balance_polynomial, balance_residual, balance_terms, damping_slope, phase_of
from .roots import _rank_within, positive_real_candidates
from .stability import is_stable

__all__ = ["SteadyStates", "harmonic_balance", "MAX_BRANCHES"]

MAX_BRANCHES = 5
_RESIDUAL_RTOL = 1e-6


@dataclass(frozen=True, eq=False)
class SteadyStates(ResultMixin):
    """All single-harmonic steady states p = A cos(Omega t - phi) on a grid of (Omega, U0).

    Attributes
    ----------
    omega, voltage : ndarray, shape S
        The (broadcast) excitation circular frequencies (rad/s) and voltage amplitudes (V).
    modal_amplitude : ndarray, shape S + (5,)
        A of every steady state, in units of the modal coordinate p, ascending, NaN-padded
        (the displacement at the point, m, is :attr:`amplitude_at_point`).
    phase : ndarray, shape S + (5,)
        Phase lag phi, rad; NaN where ``amplitude`` is NaN.
    stable : ndarray of bool, shape S + (5,)
        Slow-flow stability (:mod:`piezobeam.hb.stability`); False where NaN.
    count : ndarray of int, shape S
        Number of steady states at each point.
    shape_at_point : float
        Phi(x) at the reporting point; physical amplitude = |Phi(x)| A.
    strain_per_unit_p : float
        Peak ceramic strain per unit A (NaN when unknown).
    success : bool
        False when some points have no bounded single-harmonic steady state.
    status : Status
        SUCCESS, or NO_SOLUTION where a point has no bounded state.
    message : str
    counters : dict
        ``{"points": number of (Omega, U0) points solved}``.
    section_peak_strain : ndarray, shape S, or None
        The peak ceramic strain at which the section's moment-curvature law peaks at each
        point's voltage (:func:`piezobeam.system.section.moment_peak_strain`); None when not
        given.
    """

    omega: np.ndarray
    voltage: np.ndarray
    modal_amplitude: np.ndarray
    phase: np.ndarray
    stable: np.ndarray
    count: np.ndarray
    shape_at_point: float = 1.0
    strain_per_unit_p: float = float("nan")
    success: bool = True
    message: str = ""
    oscillator: object = field(default=None, repr=False)
    section_peak_strain: np.ndarray | None = None

    @property
    def amplitude_at_point(self) -> np.ndarray:
        """|Phi(x)| A, shape S + (5,), physical units (m for a deflection)."""
        return abs(self.shape_at_point) * self.modal_amplitude

    @property
    def peak_strain(self) -> np.ndarray:
        """Peak ceramic strain of every steady state, shape S + (5,) (NaN where unknown)."""
        return abs(self.strain_per_unit_p) * self.modal_amplitude

    @property
    def past_section_peak(self) -> np.ndarray:
        """True where a state's peak strain lies beyond the section law's maximum at its
        voltage (an extrapolation of the weak-field law), shape S + (5,); False where unknown."""
        if self.section_peak_strain is None:
            return np.zeros(self.modal_amplitude.shape, bool)
        with np.errstate(invalid="ignore"):
            return self.peak_strain > np.asarray(self.section_peak_strain)[..., None]

    @property
    def shape(self) -> tuple:
        return self.count.shape

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NO_SOLUTION)

    @property
    def counters(self) -> dict[str, int]:
        return {"points": int(self.count.size)}

    def records(self) -> list[dict]:
        """One JSON-ready record per point (flattened): ``voltage_v``, ``frequency_hz`` and, for
        each of its states (ascending), ``amplitude_m`` (at the point), ``stable`` and
        ``peak_strain`` (docs/json.md, ``piezobeam response``)."""
        count = self.count.ravel()
        flat = [a.reshape(count.size, MAX_BRANCHES) for a in (self.amplitude_at_point, self.stable, self.peak_strain)]
        return [json_value({"voltage_v": float(u), "frequency_hz": float(w) / (2 * np.pi),
                            "amplitude_m": flat[0][i, :n], "stable": flat[1][i, :n],
                            "peak_strain": flat[2][i, :n]})
                for i, (u, w, n) in enumerate(zip(self.voltage.ravel(), self.omega.ravel(), count))]

    def to_dict(self) -> dict:
        """``success``, ``status``, ``message``, ``points`` (the counter) and ``states``:
        :meth:`records`."""
        return self._core() | self.counters | {"states": self.records()}

    def plot(self, ax=None):
        """|Phi(x)| A of every state against the frequency (one voltage) or the voltage (one
        frequency): stable filled, unstable open.  Returns the Axes."""
        from . import _plot

        ax = _plot.axes(ax)
        by_voltage = np.ptp(self.voltage) > 0 and np.ptp(self.omega) == 0
        x = self.voltage if by_voltage else self.omega / (2 * np.pi)
        x = np.broadcast_to(x[..., None], self.modal_amplitude.shape)
        a = self.amplitude_at_point
        ax.plot(x[self.stable], a[self.stable], "o", color="C0", ms=3, label="stable")
        ax.plot(x[~self.stable], a[~self.stable], "o", mfc="none", color="C0", ms=3, label="unstable")
        ax.set_xlabel("voltage amplitude U0 (V)" if by_voltage else "excitation frequency (Hz)")
        ax.set_ylabel("amplitude at the point")
        ax.legend(fontsize="small")
        return ax


def _check(name, value):
    arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value.astype(float)
    if not np.all(np.isfinite(arr)):
        raise PiezobeamError(f"{name}: expected finite numbers")
    if np.any(arr < 0):
        raise PiezobeamError(f"{name}: must not be negative, got {arr[arr < 0].flat[0]:g}")
    return arr


def _as_array(name, value):
    try:
        return _check(name, value)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name}: expected numbers, got {value!r}") from None


def _degrees(osc, F, G, E=0.0):
    """True degree and factorable power of X of eq. (31) at each point (module docstring);
    ``E`` is the non-linear damping's slope (balance.damping_slope), which raises it like eps1."""
    has_g = G != 0
    cubic = (osc.eps1 != 0) | (np.asarray(E) != 0)
    degree = np.where(has_g, np.where(cubic, 5, 4), np.where(cubic, 3, 1))
    forced = F != 0
    degree = np.where(forced | has_g, degree, 0)
    lowest = np.where(forced, 0, 3)
    return degree, lowest


@keyword_arguments()
def harmonic_balance(osc, *, omega=None, frequency_hz=None, voltage, shape_at_point=1.0,
                     strain_per_unit_p=float("nan"), section_limit=None):
    """Every single-harmonic steady state of eq. (26) at Omega and U0 (broadcast).

    Solves eq. (31) for X = A^2 by batched companion-matrix eigenvalues, keeps the
    positive real roots that satisfy both balance equations (29)-(30) after
    back-substitution, and classifies each by the slow-flow Jacobian.  Where f U0 = 0,
    p = 0 is a steady state and is reported as A = 0.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega : array_like, keyword
        Excitation circular frequency Omega >= 0, rad/s; or give ``frequency_hz``.
    frequency_hz : array_like, keyword
        Excitation frequency Omega / 2 pi >= 0, Hz (instead of ``omega``).
    voltage : array_like, keyword
        Voltage amplitude U0 >= 0, V.  Broadcast against the frequency to shape S.
    shape_at_point : float, default 1
        Phi(x) at the reporting point (only stored).
    strain_per_unit_p : float, default NaN
        Peak ceramic strain per unit A (only stored).
    section_limit : callable, optional
        ``section_limit(U0) -> strain``: where the section law peaks at voltage U0 (e.g.
        ``functools.partial(moment_peak_strain, system)``); stored per point as
        ``section_peak_strain``.

    Returns
    -------
    SteadyStates

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator, harmonic_balance
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    >>> harmonic_balance(osc, omega=1.1, voltage=0.05).count.item()
    3
    """
    omega = _as_array("frequency_hz" if omega is None else "omega", to_omega(omega, frequency_hz))
    voltage = _as_array("voltage", voltage)
    omega, voltage = np.broadcast_arrays(omega, voltage)
    shape = omega.shape
    w, u = omega.ravel(), voltage.ravel()

    rows, A, phase = _candidates(osc, omega=w, voltage=u)
    stable = is_stable(osc, omega=w[rows], voltage=u[rows], a=A * np.cos(phase), b=A * np.sin(phase))
    order = np.lexsort((A, rows))
    rows, A, phase, stable = rows[order], A[order], phase[order], stable[order]
    slot = _rank_within(rows)
    amplitude, phi = np.full((w.size, MAX_BRANCHES), np.nan), np.full((w.size, MAX_BRANCHES), np.nan)
    is_st = np.zeros((w.size, MAX_BRANCHES), bool)
    amplitude[rows, slot], phi[rows, slot], is_st[rows, slot] = A, phase, stable
    count = np.bincount(rows, minlength=w.size)

    none = int(np.sum(count == 0))
    message = ("" if none == 0 else
               f"no bounded single-harmonic steady state at {none} of {count.size} point(s)")
    return SteadyStates(
        omega=omega, voltage=voltage,
        modal_amplitude=amplitude.reshape(shape + (MAX_BRANCHES,)), phase=phi.reshape(shape + (MAX_BRANCHES,)),
        stable=is_st.reshape(shape + (MAX_BRANCHES,)), count=count.reshape(shape),
        shape_at_point=float(shape_at_point), strain_per_unit_p=float(strain_per_unit_p),
        success=none == 0, message=message or "ok", oscillator=osc,
        section_peak_strain=None if section_limit is None else _per_voltage(section_limit, voltage),
    )


def _per_voltage(limit, voltage):
    """``limit`` evaluated once per distinct voltage, shape of ``voltage`` (read-only)."""
    values, inverse = np.unique(voltage, return_inverse=True)
    out = np.array([float(limit(float(u))) for u in values])[inverse].reshape(voltage.shape)
    out.setflags(write=False)
    return out


def _candidates(osc, *, omega, voltage):
    """Verified steady states as flat arrays (row, A, phi): roots of (31), and p = 0 if f U0 = 0."""
    w, u = omega, voltage
    _, _, F, G = balance_terms(osc, omega=w, voltage=u)
    degree, lowest = _degrees(osc, F, G, damping_slope(osc, omega=w))
    rows, X = positive_real_candidates(balance_polynomial(osc, omega=w, voltage=u), degree, lowest)
    A = np.sqrt(X)
    phase = phase_of(osc, omega=w[rows], voltage=u[rows], amplitude=A)
    ok = _satisfies_balance(osc, omega=w[rows], voltage=u[rows], A=A, phase=phase)
    trivial = np.flatnonzero(F == 0)
    return (np.concatenate([rows[ok], trivial]), np.concatenate([A[ok], np.zeros(trivial.size)]),
            np.concatenate([phase[ok], np.zeros(trivial.size)]))


def _satisfies_balance(osc, *, omega, voltage, A, phase):
    """Back-substitution: (A, phi) makes both balance residuals vanish (relative test)."""
    r = balance_residual(osc, omega=omega, voltage=voltage, a=A * np.cos(phase), b=A * np.sin(phase))
    k, D, F, G = balance_terms(osc, omega=omega, voltage=voltage)
    X = A * A
    scale = (np.abs(k) * A + osc.damping_at(A, omega=omega) * omega * A + 0.75 * abs(osc.eps1) * X * A
             + np.abs(F) + 0.75 * np.abs(G) * X)
    with np.errstate(invalid="ignore"):
        return np.abs(r).max(axis=-1) <= _RESIDUAL_RTOL * scale
