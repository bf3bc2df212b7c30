"""Identification of a rod's non-linear parameters from measured frequency sweeps.

A measured sweep is the amplitude at the rod's measurement point at a set of frequencies,
taken by a slow sweep up or down at one voltage (the experimenter's record of Fig. 6).  The
forward model is the rod's Ritz model on the balance (:mod:`piezobeam.mhb`): one continuation
per voltage through the records' band (Hill stability, folds located on the balance), cut into
its stable branches, and at every measured frequency the state of each branch solved there by
Newton (:mod:`piezobeam.rod.branches`).  A measured steady state is stable and lies on one of
them: each point (f, A) is compared with every branch, at equal frequency where the branch
covers f (residuals 0 and A_model / A - 1), else with the branch's nearer end, a fold
(residuals (f_fold - f) / f_scale and A_fold / A - 1), and the nearest branch in that plane is
the one it is on.  The residuals are smooth functions of the parameters (the states are the
balance's, not points of a polyline whose vertices move with the parameters), and continuous
where a model fold passes a data point.  scipy's ``least_squares`` minimises their squares on
parameters scaled by their natural sizes, as in :mod:`piezobeam.identify.parameters`
(E_c^(2) ~ E0 / S_ref^2 at the data's largest strain S_ref, and so on); the Jacobian re-solves
each point's state by Newton at the perturbed parameters.

After the fit the scaled Jacobian's singular values tell what the records determine: a
parameter is *identifiable* when it has a share of the well-determined directions (singular
value above ``rank_tolerance`` times the largest); standard errors follow from the residual
variance of the amplitudes (one measurement per point) when the data are not exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import least_squares

from ..errors import PiezobeamError
from ..mhb import frequency_response
from ..mhb.balance import Balance
from ..mhb.response import refine_state
from ..results import ResultMixin, Status, json_value, new_axes
from .branches import Branch, BranchSet, output_amplitude
from .ritz import rod_ritz

__all__ = ["RodRecord", "RodFit", "ROD_PARAMETERS", "synthesize_sweep", "fit_sweeps"]

ROD_PARAMETERS = ("youngs_modulus_1", "youngs_modulus_2", "d_1", "d_2", "quality_factor")
UNITS = {"youngs_modulus_1": "Pa", "youngs_modulus_2": "Pa", "d_1": "m/V", "d_2": "m/V",
         "quality_factor": ""}
_MARGIN = 0.002  # relative widening of the continued band beyond the data
_MISSING = 1e3  # the residual of a point no stable branch reaches, in the least-squares problem


@dataclass(frozen=True, eq=False)
class RodRecord:
    """One measured sweep of a rod.

    Attributes
    ----------
    frequency_hz : ndarray, shape (n,)
        Frequencies in the order the sweep passed them, Hz.
    amplitude_m : ndarray, shape (n,)
        Fundamental amplitude at the measurement point, m (> 0).
    voltage : float
        U0, V.
    direction : {'up', 'down'}
    """

    frequency_hz: np.ndarray
    amplitude_m: np.ndarray
    voltage: float
    direction: str

    def __post_init__(self):
        f = np.asarray(self.frequency_hz, float)
        a = np.asarray(self.amplitude_m, float)
        if f.ndim != 1 or f.shape != a.shape or f.size < 2:
            raise PiezobeamError("rod record: frequency_hz and amplitude_m must be 1-D of equal length >= 2")
        if not (np.all(np.isfinite(f)) and np.all(f > 0) and np.all(np.isfinite(a)) and np.all(a > 0)):
            raise PiezobeamError("rod record: frequencies and amplitudes must be finite and positive")
        if self.direction not in ("up", "down"):
            raise PiezobeamError(f"rod record: direction must be 'up' or 'down', got {self.direction!r}")
        if not (math.isfinite(self.voltage) and self.voltage > 0):
            raise PiezobeamError(f"rod record: voltage must be positive, got {self.voltage!r}")
        for name, arr in (("frequency_hz", f), ("amplitude_m", a)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def _with(rod, values: dict):
    return replace(rod, material=replace(rod.material, **values))


def _responses(rod, records, modes, harmonics) -> dict[float, BranchSet]:
    """The rod's stable branches at each record's voltage: one continuation per voltage through
    the band of its records (widened by ``_MARGIN``), cut into branches (:mod:`.branches`)."""
    model = rod_ritz(rod, n=modes)
    out = {}
    for voltage in sorted({float(r.voltage) for r in records}):
        f = np.concatenate([r.frequency_hz for r in records if r.voltage == voltage])
        path = frequency_response(model, voltage=voltage, band_hz=(f.min() * (1 - _MARGIN), f.max() * (1 + _MARGIN)),
                                  harmonics=harmonics)
        out[voltage] = BranchSet(path, model)
    return out


def _amplitude_on(branches: BranchSet, branch: Branch | None, frequency_hz: float) -> float:
    x = None if branch is None else branches.state(branch, 2 * math.pi * frequency_hz)
    return math.nan if x is None else branches.amplitude(x)


def _swept(branches: BranchSet, record: RodRecord) -> np.ndarray:
    """Amplitudes a slow sweep in the record's order meets: it starts on the branch of smallest
    amplitude at the first frequency (the state reached from rest), stays on a branch while the
    branch lasts, and where it ends (a fold: the jump) goes on on the branch that covers the next
    frequency (of several, the one nearest in amplitude to the end it left)."""
    out = np.full(record.frequency_hz.size, np.nan)
    current, left = None, math.nan
    for i, f in enumerate(record.frequency_hz):
        w = 2 * math.pi * f
        if current is None or not current.covers(w):
            if current is not None:
                left = float(current.amplitude_m[current.nearest_end(w)])
            covering = [b for b in branches.branches if b.covers(w)]
            if not covering:
                current = None
                continue
            levels = [float(np.interp(w, b.omega, b.amplitude_m)) for b in covering]
            key = np.abs(np.log(np.array(levels) / left)) if math.isfinite(left) else np.array(levels)
            current = covering[int(np.argmin(key))]
        out[i] = _amplitude_on(branches, current, f)
    return out


def _misfits(branches: BranchSet, record: RodRecord, frequency_scale: float):
    """(df / frequency_scale, A_model / A - 1) of every measured point, shape (n, 2), and the
    balance state each is compared with (None where it is a branch's end or there is no branch).

    Against each stable branch: the balance state at the point's frequency when the branch
    covers it (df = 0), else the branch's nearer end (a fold, located on the balance); the
    branch nearest in that plane is the one the point is on.  NaN when there is no branch."""
    out = np.full((record.frequency_hz.size, 2), np.nan)
    states: list[np.ndarray | None] = [None] * record.frequency_hz.size
    for i, (f, a) in enumerate(zip(record.frequency_hz, record.amplitude_m)):
        w, best = 2 * math.pi * f, math.inf
        for b in branches.branches:
            x = branches.state(b, w) if b.covers(w) else None
            if x is not None:
                candidate = (0.0, branches.amplitude(x) / a - 1.0)
            elif b.covers(w):
                continue
            else:
                k = b.nearest_end(w)
                candidate = ((b.omega[k] / (2 * math.pi) - f) / frequency_scale, b.amplitude_m[k] / a - 1.0)
            size = math.hypot(*candidate)
            if size < best:
                best, out[i], states[i] = size, candidate, x
    return out, states


class _Objective:
    """The fit's residuals (:func:`_misfits` of every record) in scaled parameters, and their
    Jacobian by forward differences: a perturbed parameter re-solves each point's state by
    Newton from the unperturbed one (the branch is known), and only when some point is compared
    with a branch's end is the whole response continued again."""

    def __init__(self, rod, records, names, scale, *, modes, harmonics, frequency_scale, step=1e-7):
        self.rod, self.records, self.names, self.scale = rod, records, names, scale
        self.modes, self.harmonics, self.frequency_scale, self.step = modes, harmonics, frequency_scale, step
        self.nfev = 0
        self._last: tuple | None = None
        self.raw: dict[bytes, np.ndarray] = {}  # the residuals at each x ``residual`` saw, NaN kept

    def rod_at(self, x):
        return _with(self.rod, dict(zip(self.names, np.asarray(x) * self.scale)))

    def _evaluate(self, x):
        self.nfev += 1
        cache = _responses(self.rod_at(x), self.records, self.modes, self.harmonics)
        r, states = [], []
        for rec in self.records:
            branches = cache[float(rec.voltage)]
            misfit, at = _misfits(branches, rec, self.frequency_scale)
            r.append(misfit.ravel())
            states += [None if s is None else (branches.voltage, 2 * math.pi * f, s, branches.balance.harmonics)
                       for f, s in zip(rec.frequency_hz, at)]
        return np.concatenate(r), states

    def residual(self, x):
        raw, states = self._evaluate(x)
        r = _finite(raw)
        self._last = (np.array(x, dtype=float), r, states)
        self.raw[np.asarray(x, dtype=float).tobytes()] = raw
        return r

    def raw_residual(self, x) -> np.ndarray:
        """The residuals at ``x`` with NaN where no branch reaches a point (evaluated if not seen)."""
        key = np.asarray(x, dtype=float).tobytes()
        return self.raw[key] if key in self.raw else self._evaluate(x)[0]

    def jacobian(self, x):
        if self._last is None or not np.array_equal(self._last[0], x):
            self.residual(x)
        assert self._last is not None
        x0, r0, states = self._last
        jac = np.empty((r0.size, x0.size))
        for j in range(x0.size):
            xj = x0.copy()
            xj[j] += self.step * max(1.0, abs(x0[j]))
            r = self._warm(xj, states) if all(s is not None for s in states) else None
            jac[:, j] = ((_finite(self._evaluate(xj)[0]) if r is None else r) - r0) / (xj[j] - x0[j])
        return jac

    def _warm(self, x, states):
        model = rod_ritz(self.rod_at(x), n=self.modes)
        balances: dict[int, Balance] = {}
        measured = np.concatenate([rec.amplitude_m for rec in self.records])
        out = np.zeros(2 * len(states))
        for i, (voltage, omega, guess, H) in enumerate(states):
            b = balances.setdefault(H, Balance(model, H))
            got = refine_state(b, guess, omega=omega, voltage=voltage, tolerance=1e-12, max_iterations=30)
            if got is None:
                return None
            out[2 * i + 1] = output_amplitude(b, got[0]) / measured[i] - 1.0
        return out


def _finite(r: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(r), r, _MISSING)


def predict(rod, records, *, modes: int = 1, harmonics: int = 3) -> list[np.ndarray]:
    """Model amplitudes (m) of every record: what a slow sweep in the record's order measures.

    Parameters
    ----------
    rod : Rod
    records : sequence of RodRecord
    modes, harmonics : int
        Ritz modes and harmonics of the balance.

    Returns
    -------
    list of ndarray, shape (n_i,)
        NaN where no stable branch covers the frequency.
    """
    cache = _responses(rod, records, modes, harmonics)
    return [_swept(cache[float(rec.voltage)], rec) for rec in records]


def synthesize_sweep(rod, *, voltage: float, frequency_hz, direction: str, modes: int = 1,
                     harmonics: int = 3, noise: float = 0.0, seed=None) -> RodRecord:
    """A synthetic measured sweep of ``rod`` (relative Gaussian noise ``noise``).

    Examples
    --------
    >>> import numpy as np
    >>> from piezobeam.rod import preset
    >>> rec = synthesize_sweep(preset("pic181-rod"), voltage=30.0, direction="up",
    ...                        frequency_hz=np.linspace(78300, 78600, 7))
    >>> rec.amplitude_m.shape
    (7,)
    """
    f = np.asarray(frequency_hz, float)
    f = np.sort(f) if direction == "up" else np.sort(f)[::-1]
    probe = RodRecord(f, np.ones_like(f), float(voltage), direction)
    a = predict(rod, [probe], modes=modes, harmonics=harmonics)[0]
    if not np.all(np.isfinite(a)):
        raise PiezobeamError("synthesize_sweep: the sweep does not cover every frequency")
    if noise:
        a = a * (1 + noise * np.random.default_rng(seed).standard_normal(a.size))
    return RodRecord(f, a, float(voltage), direction)


@dataclass(frozen=True, eq=False)
class RodFit(ResultMixin):
    """The fitted rod parameters and what the records determine.

    Attributes
    ----------
    names : tuple of str
    values, start : dict
        Fitted and starting values, SI.
    stderr : dict
        Standard errors from the residual variance (0 for exact data), SI.
    singular_values : ndarray, shape (p,)
        Of the Jacobian in scaled parameters, descending.
    identifiable, not_identifiable : tuple of str
    rod : Rod
        The rod at the fitted values.
    residual_rms : float
        RMS of the relative residuals.
    success : bool
    message : str
    nfev : int
        Forward evaluations (continuations) used.
    njev : int
        Jacobian evaluations of the least-squares solver (also as ``counters``, with ``nfev``).
    records : tuple of RodRecord
        The fitted records.
    residuals : ndarray, shape (N, 2)
        Per measured point (the records' points in turn): (f_model - f) / ``frequency_scale_hz``
        and A_model / A - 1 against the model state it is compared with at the fitted values
        (module docstring); NaN where no stable branch reaches the point.
    frequency_scale_hz : float
        The frequency scale of the residuals, Hz.
    status : piezobeam.results.Status
        SUCCESS, or NOT_CONVERGED when the least-squares solver stopped short (property).
    """

    names: tuple
    values: dict
    start: dict
    stderr: dict
    singular_values: np.ndarray
    identifiable: tuple
    not_identifiable: tuple
    rod: object
    residual_rms: float
    success: bool
    message: str
    nfev: int
    njev: int = 0
    records: tuple = field(default=(), repr=False)
    residuals: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    frequency_scale_hz: float = math.nan

    _counters: ClassVar[tuple[str, ...]] = ("nfev", "njev")

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the parameters, what the records determine, and how the fit ended."""
        return json_value({"parameters": list(self.names), "values": self.values, "start": self.start,
                           "stderr": self.stderr, "units": {n: UNITS[n] for n in self.names},
                           "singular_values": self.singular_values,
                           "identifiable": list(self.identifiable), "not_identifiable": list(self.not_identifiable),
                           "residual_rms": self.residual_rms, **self._core(), **self.counters})

    def plot(self, ax: Any = None) -> Any:
        """Measured amplitudes (dots) and the model states they are compared with at the fitted
        values (crosses), per record, in um against kHz; returns the Axes."""
        ax = new_axes(ax)
        start = 0
        for k, rec in enumerate(self.records):
            n = rec.frequency_hz.size
            r = self.residuals[start:start + n]
            start += n
            label = f"{rec.voltage:g} V {rec.direction}"
            ax.plot(rec.frequency_hz / 1e3, rec.amplitude_m * 1e6, ".", color=f"C{k}", label=f"{label}: measured")
            f_model = rec.frequency_hz + r[:, 0] * self.frequency_scale_hz
            ax.plot(f_model / 1e3, rec.amplitude_m * (1 + r[:, 1]) * 1e6, "x", color=f"C{k}",
                    label=f"{label}: model")
        ax.set_xlabel("frequency (kHz)")
        ax.set_ylabel("amplitude (um)")
        if self.records:
            ax.legend(fontsize="small")
        return ax


def _scales(rod, names, start, records) -> np.ndarray:
    """Natural sizes (module docstring) unless the start is larger than a thousandth of them."""
    mat = rod.material
    e0 = 1.0 / (mat.compliance_33E if rod.electrodes == "ends" else mat.compliance_11E)
    d0 = abs(mat.d33 if rod.electrodes == "ends" else mat.d31)
    model = rod_ritz(rod, n=1)
    peak = max(float(np.max(r.amplitude_m)) for r in records)
    per_unit = float(np.max(model.peak_strain(np.ones((1, 1))))) / abs(float(model.output[0]))
    s_ref = max(peak * per_unit, 1e-9)
    natural = {"youngs_modulus_1": e0 / s_ref, "youngs_modulus_2": e0 / s_ref**2,
               "d_1": d0 / s_ref, "d_2": d0 / s_ref**2, "quality_factor": 1000.0}
    return np.array([abs(start[n]) if abs(start[n]) >= 1e-3 * natural[n] else natural[n] for n in names])


def fit_sweeps(rod, records, parameters=("youngs_modulus_2",), *, start=None, modes: int = 1,
               harmonics: int = 3, rank_tolerance: float = 1e-6, tolerance: float = 1e-10,
               frequency_scale_hz: float | None = None, max_nfev: int | None = None) -> RodFit:
    """Least-squares fit of the rod's non-linear (and damping) parameters to measured sweeps.

    Parameters
    ----------
    rod : Rod
        Linear data, and the starting values of the parameters.
    records : RodRecord or sequence of RodRecord
    parameters : sequence of str
        Any of ``youngs_modulus_1, youngs_modulus_2, d_1, d_2, quality_factor``.
    start : dict, optional
        Starting values overriding the rod's, SI.
    modes, harmonics : int
        Ritz modes and harmonics of the forward model.
    rank_tolerance : float
        Relative singular value below which a direction counts as undetermined.
    frequency_scale_hz : float, optional
        The frequency that weighs like a 100 % amplitude error in the distance of a point
        beyond a model fold to the fold (module docstring); default a tenth of the data's band.

    Returns
    -------
    RodFit

    Raises
    ------
    PiezobeamError
        For an unknown parameter name or no records.
    """
    records = (records,) if isinstance(records, RodRecord) else tuple(records)
    if not records:
        raise PiezobeamError("fit_sweeps: no records to fit")
    names = tuple(parameters)
    bad = [n for n in names if n not in ROD_PARAMETERS]
    if bad or not names:
        raise PiezobeamError(f"unknown rod parameter {bad[0] if bad else None!r}; the parameters that can "
                             f"be fitted are {', '.join(ROD_PARAMETERS)}")
    current = {n: float(getattr(rod.material, n)) for n in names}
    start = {**current, **(start or {})}
    scale = _scales(rod, names, start, records)
    lower = np.array([1.0 / s if n == "quality_factor" else -np.inf for n, s in zip(names, scale)])
    fscale = frequency_scale_hz or max(float(np.ptp(np.concatenate([r.frequency_hz for r in records]))) / 10, 1e-9)
    objective = _Objective(rod, records, names, scale, modes=modes, harmonics=harmonics, frequency_scale=fscale)
    x0 = np.array([start[n] for n in names]) / scale
    sol = least_squares(objective.residual, x0, jac=objective.jacobian, bounds=(lower, np.inf), xtol=tolerance,
                        ftol=tolerance, gtol=tolerance, max_nfev=max_nfev or 30 * (len(names) + 1))
    s = np.linalg.svd(sol.jac, compute_uv=False)
    _, _, vt = np.linalg.svd(sol.jac)
    good = s > rank_tolerance * s[0] if s.size and s[0] > 0 else np.zeros(len(names), bool)
    share = (vt[good] ** 2).sum(axis=0) if good.any() else np.zeros(len(names))
    identifiable = tuple(n for n, w in zip(names, share) if w > 0.5)
    # the frequency components only keep a point beyond a model fold continuous (they vanish
    # where the branch covers the point): a point's measurement is its amplitude, one per point
    jac, amp = sol.jac[1::2], sol.fun[1::2]
    sigma2 = float(amp @ amp) / max(amp.size - len(names), 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cov = sigma2 * np.linalg.pinv(jac.T @ jac)
    values = dict(zip(names, (sol.x * scale).tolist()))
    stderr = dict(zip(names, (np.sqrt(np.maximum(np.diag(cov), 0.0)) * scale).tolist()))
    rms = float(np.sqrt(np.mean(sol.fun**2)))  # of both components of every point
    residuals = objective.raw_residual(sol.x).reshape(-1, 2)
    return RodFit(names, values, start, stderr, s, identifiable,
                  tuple(n for n in names if n not in identifiable), _with(rod, values), rms,
                  bool(sol.success), str(sol.message), objective.nfev, njev=int(sol.njev or 0), records=records,
                  residuals=residuals, frequency_scale_hz=float(fscale))
