"""Frequency response of eq. (26): every branch, its stability, and the jump points.

For a fixed amplitude A (X = A^2) the balance K A = P cos(phi), D A = Q sin(phi) is a
quadratic in w = Omega^2 (P and Q do not depend on Omega):

    m^2 w^2 + (d^2 rho - 2 m kappa) w + kappa^2 - P^2 / X = 0,
    kappa = c + 3/4 eps1 X,  rho = P^2 / Q^2,

so the response curve Omega(A) is explicit and smooth through its folds.  A vertical tangent
of A(Omega) (dOmega/dA = 0, a saddle-node and jump point) is where dF/dX = 0 on the curve
F(w, X) = X Q^2 (kappa - m w)^2 + d^2 w X P^2 - P^2 Q^2 = 0; the peaks of A(Omega) are where
the two roots w merge (zero discriminant).

With non-linear damping d becomes d_eq = d + X (mu2 / 4 + 3/4 mu3 w) (docs/damping.md): the
polynomial in w stays a quadratic with mu2 alone and becomes a cubic with mu3
(:func:`_w_polynomial`), still with at most two positive roots, the two sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .._frequency import TWO_PI, band_to_omega, keyword_arguments
from ..results import Jump, json_value
from . import _plot
from ._view import StatesView
from .balance import damping_law, damping_of, phase_of
from .folds import _fold_function, _polish_fold, _polish_top, _pq, coupling_zero, polish_top
from .stability import stable_at
from .steady import harmonic_balance

__all__ = ["Jump", "FrequencyResponse", "frequency_response", "response_curve", "jump_points",
           "fold_points", "jump_from_fold",
           "peak_amplitudes", "search_range"]


def _w_polynomial(osc, voltage, X):
    """Coefficients (c3, c2, c1, c0) of F(w, X) / (X Q^2) as a polynomial in w = Omega^2.

    With the non-linear damping d_eq = delta + eta w (delta = d + mu2 X / 4,
    eta = 3/4 mu3 X, docs/damping.md) and rho = P^2 / Q^2:
    c3 = rho eta^2, c2 = m^2 + 2 rho delta eta, c1 = rho delta^2 - 2 m kappa,
    c0 = kappa^2 - P^2 / X; a quadratic (c3 = 0) without mu3.
    """
    P, Q, kappa = _pq(osc, voltage, X)
    delta, _ = damping_of(osc, X, omega_squared=0.0)
    eta = damping_law(osc)[1] * X
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = P**2 / Q**2
        return (rho * eta**2, osc.m**2 + 2 * rho * delta * eta, rho * delta**2 - 2 * osc.m * kappa,
                kappa**2 - P**2 / X)


def _discriminant(osc, voltage, X):
    """Discriminant of the polynomial in w (normalised); zero at the peaks of A(Omega).

    Positive where the curve has its two sides at X (for the cubic of the rate damping:
    three real roots, the two sides and a negative one)."""
    c3, c2, c1, c0 = _w_polynomial(osc, voltage, X)
    with np.errstate(divide="ignore", invalid="ignore"):
        if not getattr(osc, "mu3", 0.0):
            return c1**2 - 4 * c2 * c0
        return (18 * c3 * c2 * c1 * c0 - 4 * c2**3 * c0 + c2**2 * c1**2 - 4 * c3 * c1**3
                - 27 * c3**2 * c0**2) / c2**2


def _sides(osc, voltage, X):
    """w = Omega^2 on the lower and upper side of the curve, shape (2,) + X.shape (NaN: none).

    The positive roots of the polynomial in w (:func:`_w_polynomial`); it has at most two
    (Descartes: c3, c2 > 0), and a single one is the upper side."""
    c3, c2, c1, c0 = _w_polynomial(osc, voltage, X)
    if getattr(osc, "mu3", 0.0):
        return _cubic_sides(c3, c2, c1, c0)
    with np.errstate(divide="ignore", invalid="ignore"):
        beta = c1 / c2
        disc = beta**2 - 4 * c0 / c2
        disc = np.where((disc < 0) & (disc > -1e-12 * beta**2), 0.0, disc)  # round-off at a peak
        root = np.sqrt(disc)
        w = np.stack([-beta - root, -beta + root]) / 2
    return np.where(np.isfinite(w) & (w > 0), w, np.nan)


def has_nonlinear_damping(osc) -> bool:
    """True when ``osc`` carries mu2 or mu3 (the closed constant-d top forms do not apply)."""
    return bool(getattr(osc, "mu2", 0.0) or getattr(osc, "mu3", 0.0))


def top_w(osc, X):
    """w = Omega^2 of the double root of the polynomial in w at a top X (sides merging).

    The larger zero of dF/dw, -c1 / (c2 + sqrt(c2^2 - 3 c3 c1)); for a constant d this is
    kappa / m - d^2 P^2 / (2 m^2 Q^2) (:func:`~piezobeam.hb.folds.top_omega2`)."""
    c3, c2, c1, _ = _w_polynomial(osc, 1.0, X)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -c1 / (c2 + np.sqrt(c2 * c2 - 3 * c3 * c1))


def scanned_tops(osc, voltage, x_range, n=3000):
    """Every top X = A^2 in ``x_range`` (sign changes of :func:`_discriminant` on a geometric
    grid, brentq-refined) whose double root w is positive; shape (n_tops,), ascending."""
    X = _sign_change_roots(lambda x: _discriminant(osc, voltage, x), _x_grid(*x_range, n=n))
    w = top_w(osc, X)
    keep = np.isfinite(w) & (w > 0)
    return np.array([polish_top(osc, voltage, x, omega_squared=y)[0] for x, y in zip(X[keep], w[keep])], float)


def _cubic_sides(c3, c2, c1, c0):
    """:func:`_sides` for a cubic in w: companion-matrix roots, batched."""
    c3, c2, c1, c0 = np.broadcast_arrays(*(np.asarray(c, float) for c in (c3, c2, c1, c0)))
    shape = c3.shape
    rows = np.stack([c.ravel() for c in (c3, c2, c1, c0)], axis=-1)
    out = np.full((2, rows.shape[0]), np.nan)
    fine = np.all(np.isfinite(rows), axis=1) & (rows[:, 0] > 0)
    if fine.any():
        r = rows[fine]
        comp = np.zeros((r.shape[0], 3, 3))
        comp[:, 0, :] = -r[:, 1:] / r[:, :1]
        comp[:, 1, 0] = comp[:, 2, 1] = 1.0
        roots = np.linalg.eigvals(comp)
        real = np.abs(roots.imag) <= 1e-7 * np.abs(roots)  # a merging pair at a peak
        w = np.where(real & (roots.real > 0), roots.real, np.nan)
        w = np.sort(w, axis=1)  # NaN last
        count = np.isfinite(w).sum(axis=1)
        lower = np.where(count >= 2, w[:, 0], np.nan)
        upper = np.where(count >= 2, w[:, 1], np.where(count == 1, w[:, 0], np.nan))
        out[0, fine], out[1, fine] = lower, upper
    return out.reshape((2,) + shape)


class _NonFinite(Exception):
    """A bracket of :func:`_sign_change_roots` holds a non-finite value (a pole, or a side of
    the curve that ends inside it): it is no root."""


def _sign_change_roots(func, grid):
    """Roots of a scalar function bracketed by sign changes on ``grid`` (brentq-refined).

    A bracket in which the function is not finite somewhere (the fold function divides by
    Q^2, and a side of the curve can end inside a bracket) holds no root and is skipped.
    """
    values = func(grid)
    ok = np.isfinite(values[:-1]) & np.isfinite(values[1:])
    idx = np.flatnonzero(ok & (np.sign(values[:-1]) * np.sign(values[1:]) < 0))

    def f(x):
        value = float(func(np.asarray(x)))
        if not np.isfinite(value):
            raise _NonFinite
        return value

    roots = []
    for i in idx:
        try:
            # a bracket whose scalar end values disagree with the vectorised ones (a sign
            # change at rounding level) is not a root
            if f(grid[i]) * f(grid[i + 1]) < 0:
                roots.append(brentq(f, grid[i], grid[i + 1], xtol=1e-15 * grid[i + 1], rtol=1e-15))
        except _NonFinite:
            continue
    return np.array(roots, float)


def _x_grid(lo, hi, n=3000, peaks=()):
    """Geometric X grid on [lo, hi], refined towards each peak amplitude in ``peaks``."""
    parts = [np.geomspace(lo, hi, n)]
    for a in peaks:
        parts.append((a * (1 - np.geomspace(1e-12, 0.2, 400))) ** 2)
        parts.append([a * a])
    X = np.unique(np.concatenate(parts))
    return X[(X >= lo) & (X <= hi)]


def search_range(osc, voltage, *, omega_band, amplitudes):
    """X = A^2 range holding every fold and peak of the curve in the band.

    From the steady amplitudes found on a frequency grid, widened by a factor 4 each way,
    and up to the bound A <= |Q| / (d Omega) of the sin-balance at g = 0, so that peaks
    sharper than the grid are not missed.  ``omega_band`` in rad/s.
    """
    A = np.asarray(amplitudes, float)
    A = A[np.isfinite(A) & (A > 0)]
    lo, hi = 0.25 * A.min() ** 2, 4.0 * A.max() ** 2
    if osc.d > 0 and omega_band[0] > 0:
        hi = max(hi, 4.0 * (osc.f * voltage / (osc.d * omega_band[0])) ** 2)
    return lo, hi


def peak_amplitudes(osc, voltage, x_range):
    """Amplitudes A of the peaks of A(Omega) with X = A^2 in ``x_range`` (zero discriminant).

    Returns
    -------
    ndarray, shape (n_peaks,)
        A, units of p; the peak frequency is sqrt(w) from :func:`response_curve`.
    """
    if has_nonlinear_damping(osc):
        return np.sqrt(scanned_tops(osc, voltage, x_range))
    X = _sign_change_roots(lambda x: _discriminant(osc, voltage, x), _x_grid(*x_range))
    return np.sqrt(np.array([_polish_top(osc, voltage, x) for x in X], float))


def fold_points(osc, voltage, *, omega_band, x_range):
    """Vertical tangents (dOmega/dA = 0, saddle-nodes) of the response curve in the band
    ``omega_band`` (rad/s), with X = A^2 searched in ``x_range``.

    Returns
    -------
    omega, amplitude, phase : ndarray, shape (n,)
        Omega (rad/s), A (units of p) and phi (rad) of each fold, ascending in Omega.
    """
    grid = _x_grid(*x_range, peaks=peak_amplitudes(osc, voltage, x_range))
    crossing = coupling_zero(osc)
    folds = []
    for side in (0, 1):
        def fold(x, side=side):
            return _fold_function(osc, voltage, x, omega_squared=_sides(osc, voltage, x)[side])
        for X in _sign_change_roots(fold, grid):
            if abs(X - crossing) <= 1e-9 * X:
                continue  # the sides touch and swap there (P = 0): no fold
            X, w = _polish_fold(osc, voltage, float(X), omega_squared=float(_sides(osc, voltage, X)[side]))
            omega = float(np.sqrt(w))
            if omega_band[0] <= omega <= omega_band[1]:
                folds.append((omega, float(np.sqrt(X))))
    folds.sort()
    omega = np.array([f[0] for f in folds], float)
    amplitude = np.array([f[1] for f in folds], float)
    return omega, amplitude, phase_of(osc, omega=omega, voltage=voltage, amplitude=amplitude)


@keyword_arguments()
def jump_points(osc, *, omega_band, voltage, x_range):
    """The jumps at the vertical tangents (dOmega/dA = 0) of the response with Omega in the band.

    Each fold is reached by a slow sweep in one direction (the one in which its branch
    ends); the jump lands where the slow flow (:mod:`piezobeam.hb.slowflow`) takes the fold
    state once the frequency has moved past the fold by 1e-4 Omega in that direction.

    Parameters
    ----------
    osc : SingleModeOscillator
    voltage : float
        U0, V.
    omega_band : (float, float)
        Omega range, rad/s.
    x_range : (float, float)
        Range of X = A^2 searched.

    Returns
    -------
    tuple of Jump
        Sorted by frequency.  Folds from which the state runs away (no bounded state to
        land on) are left out.
    """
    jumps = []
    for omega, amplitude, phase in zip(*fold_points(osc, voltage, omega_band=omega_band, x_range=x_range)):
        jump = jump_from_fold(osc, voltage, omega=float(omega), amplitude=float(amplitude), phase=float(phase))
        if jump is not None:
            jumps.append(jump)
    return tuple(jumps)


#: Relative frequency step past a fold from which the jump's slow flow starts.
FOLD_OVERSHOOT = 1e-4


def jump_from_fold(osc, voltage, *, omega, amplitude, phase, keep_runaway=False):
    """The Jump of a slow sweep at the fold (``omega`` in rad/s, ``amplitude`` A in units of p,
    ``phase`` in rad), or None.

    The sweep direction is the one in which the fold's branch ends (fewer steady states
    just past the fold); the destination is the stable state the slow flow reaches from
    the fold state at Omega (1 +- FOLD_OVERSHOOT), beyond the fold.  When the flow runs
    away: None, or with ``keep_runaway`` a Jump up to an infinite amplitude.
    """
    from .slowflow import settle

    delta = FOLD_OVERSHOOT * omega
    below, above = harmonic_balance(osc, omega=[omega - delta, omega + delta], voltage=voltage).count
    sweep = "up" if below > above else "down"
    past = omega + delta if sweep == "up" else omega - delta
    end = settle(osc, omega=past, voltage=voltage, start=complex(amplitude * np.exp(1j * phase)))
    if not end.success:
        if not keep_runaway:
            return None
        return Jump(frequency_hz=omega / TWO_PI, from_m=amplitude, to_m=float("inf"), direction="up",
                    sweep=sweep, from_modal_amplitude=amplitude, to_modal_amplitude=float("inf"),
                    from_phase=phase)
    return Jump(frequency_hz=omega / TWO_PI, from_m=amplitude, to_m=end.amplitude,
                direction="up" if end.amplitude > amplitude else "down", sweep=sweep,
                from_modal_amplitude=amplitude, to_modal_amplitude=end.amplitude,
                to_phase=end.phase, from_phase=phase)


def response_curve(osc, voltage, amplitudes):
    """The frequency response parametrised by amplitude: Omega on both sides of each peak.

    Parameters
    ----------
    osc : SingleModeOscillator
    voltage : float
        U0, V.
    amplitudes : array_like, shape (M,)
        A, units of p.

    Returns
    -------
    omega : ndarray, shape (2, M)
        Omega (rad/s) on the lower and upper side; NaN where that side does not exist.
    stable : ndarray of bool, shape (2, M)
    """
    A = np.asarray(amplitudes, float)
    omega = np.sqrt(_sides(osc, voltage, A * A))
    return omega, stable_at(osc, omega=omega, voltage=voltage, amplitude=A)


@dataclass(frozen=True, eq=False)
class FrequencyResponse(StatesView):
    """Steady states over a frequency band at one voltage, all branches (paper section 4.3).

    Attributes
    ----------
    states : SteadyStates, shape (N,)
        On the frequency grid ``omega``: every branch, ascending, with stability.
    curve_modal_amplitude : ndarray, shape (M,)
        A of the amplitude-parametrised response curve, units of p.
    curve_omega : ndarray, shape (2, M)
        Omega on the lower/upper side of the curve, rad/s, NaN outside the band.
    curve_stable : ndarray of bool, shape (2, M)
    jumps : tuple of Jump
        Amplitudes ``from_m``/``to_m`` at the point (|Phi(x)| A).
    strain_limit : float
        Peak strain above which the material law is extrapolated.
    amplitude_label : str
        (``strain_limit`` and ``amplitude_label`` by keyword.)

    ``success``, ``status``, ``message`` and ``counters`` are those of ``states``;
    :meth:`to_dict` is what ``piezobeam frf --json`` prints (docs/json.md).
    """

    curve_modal_amplitude: np.ndarray
    curve_omega: np.ndarray
    curve_stable: np.ndarray
    jumps: tuple

    @property
    def omega(self) -> np.ndarray:
        return self.states.omega

    @property
    def voltage(self) -> float:
        return float(self.states.voltage.flat[0])

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.states.omega / (2 * np.pi)

    def plot(self, ax=None):
        """Draw the response curve (stable solid, unstable dashed) and the jumps.

        Returns
        -------
        matplotlib.axes.Axes
        """
        ax = _plot.axes(ax)
        s = abs(self.states.shape_at_point)
        A = self.curve_modal_amplitude
        x = np.concatenate([self.curve_omega[0], self.curve_omega[1][::-1]]) / _plot.TWO_PI
        y = s * np.concatenate([A, A[::-1]])
        st = np.concatenate([self.curve_stable[0], self.curve_stable[1][::-1]])
        _plot.branches(ax, x, y, st, label=f"U0 = {self.voltage:g} V")
        for j in self.jumps:
            ax.annotate("", xy=(j.frequency_hz, j.to_m), xytext=(j.frequency_hz, j.from_m),
                        arrowprops=dict(arrowstyle="->", color="C3", lw=1))
        ax.set_xlim(self.frequency_hz[0], self.frequency_hz[-1])
        ax.set_ylim(bottom=0)
        return self._finish_plot(ax, "excitation frequency (Hz)")

    def to_dict(self) -> dict:
        """``frequency_hz``; per frequency ``amplitude_m``, ``stable``, ``peak_strain`` (lists
        of each state, ascending); ``jumps``; ``voltage_v``, ``strain_limit``, ``message``,
        ``success``, ``status`` and the counters."""
        records = self.states.records()
        rows = {k: [r[k] for r in records] for k in ("amplitude_m", "stable", "peak_strain")}
        return json_value(self._core() | self.counters | {
            "frequency_hz": self.frequency_hz, **rows, "jumps": [j.to_dict() for j in self.jumps],
            "voltage_v": self.voltage, "strain_limit": self.strain_limit})


@keyword_arguments()
def frequency_response(osc, *, omega_band=None, band_hz=None, voltage, points=400, shape_at_point=1.0,
                       strain_per_unit_p=float("nan"), strain_limit=1e-4,
                       amplitude_label="amplitude A"):
    """All single-harmonic steady states over a frequency band, with their jump points.

    Parameters
    ----------
    osc : SingleModeOscillator
    omega_band : (float, float) or array_like, shape (N,), keyword
        Omega range in rad/s (sampled with ``points`` points) or the grid itself.
    band_hz : (float, float) or array_like, shape (N,), keyword
        The same in Hz (instead of ``omega_band``).
    voltage : float, keyword
        U0 >= 0, V.
    points : int, default 400
    shape_at_point : float
        Phi(x) at the reporting point.
    strain_per_unit_p : float
        Peak ceramic strain per unit A (NaN: unknown).
    strain_limit : float, default 1e-4
        Peak strain beyond which the material law is extrapolated (plots shade it).
    amplitude_label : str

    Returns
    -------
    FrequencyResponse

    Examples
    --------
    >>> from piezobeam.hb import SingleModeOscillator, frequency_response
    >>> osc = SingleModeOscillator(m=1.0, d=0.02, c=1.0, eps1=0.1, f=1.0)
    >>> [j.direction for j in frequency_response(osc, omega_band=(0.8, 1.5), voltage=0.05).jumps]
    ['up', 'down']
    """
    grid = band_to_omega(omega_band, band_hz)
    if grid.size == 2:
        grid = np.linspace(grid[0], grid[1], int(points))
    voltage = float(voltage)
    states = harmonic_balance(osc, omega=grid, voltage=voltage, shape_at_point=shape_at_point,
                              strain_per_unit_p=strain_per_unit_p)
    A = states.modal_amplitude[np.isfinite(states.modal_amplitude) & (states.modal_amplitude > 0)]
    band = (float(grid.min()), float(grid.max()))
    if A.size == 0:
        empty = np.full((2, 0), np.nan)
        return FrequencyResponse(states, np.zeros(0), empty, empty.astype(bool), (),
                                 strain_limit=float(strain_limit), amplitude_label=amplitude_label)
    x_range = search_range(osc, voltage, omega_band=band, amplitudes=A)
    amplitudes = _curve_amplitudes(osc, voltage, A.min(), A.max(), x_range)
    omega, stable = response_curve(osc, voltage, amplitudes)
    inside = (omega >= band[0]) & (omega <= band[1])
    return FrequencyResponse(
        states=states, curve_modal_amplitude=amplitudes,
        curve_omega=np.where(inside, omega, np.nan), curve_stable=stable & inside,
        jumps=tuple(j.at_point(shape_at_point) for j in jump_points(osc, omega_band=band, voltage=voltage,
                                                                    x_range=x_range)),
        strain_limit=float(strain_limit), amplitude_label=amplitude_label)


def _curve_amplitudes(osc, voltage, a_min, a_max, x_range, n=1500):
    """A grid for the parametrised curve, clustered towards each peak."""
    peaks = peak_amplitudes(osc, voltage, x_range)
    parts = [np.geomspace(0.5 * a_min, max([1.05 * a_max, *peaks]), n)]
    for a in peaks:
        parts.append(a * (1 - np.geomspace(1e-10, 0.2, 200)))
        parts.append([a])
    A = np.unique(np.concatenate(parts))
    return A[A > 0]
