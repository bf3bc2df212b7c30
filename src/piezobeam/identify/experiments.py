"""Experiments and their forward models: the measured harmonics predicted by a balance.

An :class:`Experiment` is a system, its measured harmonics (:class:`.observations.HarmonicData`,
the table ``piezobeam harmonics`` writes) and a forward model of :data:`FORWARD_MODELS`:
``ritz``, the multi-harmonic balance of the Ritz model on the given modes (one mode: eq. (26)
with every term); ``hb``, the same on one mode at H = 1; ``fe``, the balance of the finite
elements.  The residual of a recorded scalar is (model - data) / se; a harmonic recorded
with its phase gives the real and imaginary parts of X_model - X_data, weighted by
sqrt((se_A^2 + (A se_phi)^2) / 2), so sum r^2 is chi^2 with the noise the records carry.

A state is found by Newton from the previous evaluation's, else from the linear solution
turned onto the measured fundamental (the branch the data lie on), else by stepping the
voltage up; a sweep's scalars by the engine's continuation (:mod:`.sweeps`).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from ..errors import PiezobeamError
from ..system import PiezoBeam
from .observations import HarmonicData
from .parameters import ParameterSpace, balanced_scales
from .problem import fitted_material_name
from .sweeps import sweep_features

__all__ = ["Experiment", "FORWARD_MODELS", "PENALTY"]

PENALTY = 1e3  # residual of a scalar whose state the balance cannot find
_NEWTON_TOL, _NEWTON_FLOOR, _NEWTON_MAX = 1e-11, 1e-8, 30


class RitzForward:
    """Multi-harmonic balance of the Ritz model on ``modes`` (0-based)."""

    name = "ritz"

    def model(self, system, modes, point, modal):
        from ..mhb.models import ritz_model
        from ..rom import reduced_model

        return ritz_model(reduced_model(system, modes=modes, modal=modal), point=point)

    def harmonics(self, H: int) -> int:
        return H


class SingleHarmonicForward(RitzForward):
    """The balance of one mode at H = 1."""

    name = "hb"

    def harmonics(self, H: int) -> int:
        return 1


class FEForward:
    """Multi-harmonic balance of the finite elements (the system's default mesh)."""

    name = "fe"

    def model(self, system, modes, point, modal):
        from ..fem import FEModel
        from ..mhb.models import fem_model

        return fem_model(FEModel.from_system(system), point=point)

    def harmonics(self, H: int) -> int:
        return H


FORWARD_MODELS = MappingProxyType({f.name: f for f in (RitzForward(), SingleHarmonicForward(), FEForward())})


@dataclass(frozen=True, eq=False)
class Experiment:
    """One experiment: a system (layout, supports, E_c^(0), d31^(0); the start of every
    parameter), its measured harmonics ``data`` (None: only ``sweeps``), the forward ``model``
    ({'ritz', 'hb', 'fe'}) on ``modes`` (n for modes 1..n, or 1-based numbers; one for ``hb``)
    with ``harmonics`` H, what is fitted (``record``, :mod:`.observations`; None: all the table
    holds) and the fitted ``material`` (default the only piezoelectric one).
    """

    name: str
    system: PiezoBeam
    data: HarmonicData | None
    model: str = "ritz"
    modes: Any = (1,)  # n or 1-based mode numbers; a tuple of them after construction
    harmonics: int = 3
    record: tuple | None = None
    material: str | None = None
    sweeps: tuple = ()

    def __post_init__(self):
        where = f"experiment {self.name!r}"
        if self.model not in FORWARD_MODELS:
            raise PiezobeamError(f"{where}: model: unknown {self.model!r}; expected one of {', '.join(FORWARD_MODELS)}")
        modes = self.modes
        if isinstance(modes, (int, np.integer)) and not isinstance(modes, bool):
            modes = tuple(range(1, int(modes) + 1))
        modes = tuple(int(k) for k in np.atleast_1d(modes))
        if not modes or min(modes) < 1 or (self.model == "hb" and len(modes) != 1):
            raise PiezobeamError(f"{where}: modes: expected 1-based mode numbers (one for 'hb'), got {self.modes!r}")
        if not (isinstance(self.harmonics, (int, np.integer)) and self.harmonics >= 1):
            raise PiezobeamError(f"{where}: harmonics: expected a positive integer, got {self.harmonics!r}")
        sweeps = tuple(self.sweeps)
        if self.data is None and not sweeps:
            raise PiezobeamError(f"{where}: no data: give a harmonics table or sweeps")
        record = () if self.data is None else self.data.check_record(self.record)
        H = FORWARD_MODELS[self.model].harmonics(int(self.harmonics))
        for k in (2, 3):
            if str(k) in record and k > H:
                raise PiezobeamError(f"{where}: record {k!r}: the model balances harmonics 0..{H} only "
                                     f"(raise harmonics, or use model 'ritz')")
        if self.data is not None:
            for x, line in zip(self.data.point, self.data.lines):
                try:
                    self.system.check_point(float(x), "point")
                except PiezobeamError as err:
                    raise PiezobeamError(f"{self.data.source}:{line}: {err}") from None
        for sweep in sweeps:
            self.system.check_point(sweep.point, f"{where}: sweep at {sweep.voltage:g} V: point")
        object.__setattr__(self, "sweeps", sweeps)
        object.__setattr__(self, "modes", modes)
        object.__setattr__(self, "record", record)
        object.__setattr__(self, "harmonics", H)

    @property
    def forward(self):
        return FORWARD_MODELS[self.model]

    @property
    def observed(self) -> tuple:
        """What is fitted: the records of the table, then the sweep scalars."""
        return tuple(self.record or ()) + tuple(dict.fromkeys(n for s in self.sweeps for n in s.measured))


class _Setup:
    """An experiment with its modes, parameter space, selected data and the states found."""

    def __init__(self, exp: Experiment, names, start, calibrate: bool, counter, modal=None):
        from ..modal import exact_modes
        from ..rom import reduced_model

        self.exp, self.counter = exp, counter
        self.material = fitted_material_name(exp.system, exp.material)
        self.modes0 = tuple(k - 1 for k in exp.modes)
        self.modal = exact_modes(exp.system, max(max(exp.modes), 1)) if modal is None else modal
        rom = reduced_model(exp.system, modes=self.modes0[:1], modal=self.modal)
        points, amplitudes = ([], []) if exp.data is None else (list(exp.data.point), list(exp.data.amplitude[:, 1]))
        for sweep in exp.sweeps:
            points.append(sweep.point)
            amplitudes.append(sweep.peak_m[0] if sweep.peak_m is not None else np.nan)
        phi = abs(float(np.asarray(rom.shape_values(np.array([float(np.median(points))])))[0, 0]))
        strain = float(np.nanmax(np.array(amplitudes + [np.nan], float)) / max(phi, 1e-300)
                       * np.ravel(rom.peak_strain(np.eye(1)))[0])
        self.strain = strain if np.isfinite(strain) and strain > 0 else 1e-4  # S_ref of the data
        omega = float(self.modal.omega[self.modes0[0]])
        space = ParameterSpace.build(exp.system, self.material, names, self.strain, omega, start,
                                     frequency_scale=1.0 if calibrate else None)
        self.space = balanced_scales(space, self.strain)
        self.points = np.unique(exp.data.point) if exp.data is not None else np.zeros(0)
        self.states: dict = {}

    def residuals(self, values: dict) -> np.ndarray:
        """Weighted residuals (module docstring) at parameter values (SI, by local name)."""
        from ..mhb import Balance

        system = _system_at(self.space, values)
        d = self.exp.data
        out: list = [None] * (0 if d is None else len(d))
        for x in self.points:
            bal = Balance(self.exp.forward.model(system, self.modes0, float(x), self.modal), self.exp.harmonics)
            for i in np.flatnonzero(d.point == x):  # type: ignore[union-attr]  # points are d's
                state = self._state(bal, i)
                out[i] = _row_residuals(d, i, self.exp.record, None if state is None else  # type: ignore[arg-type]
                                        bal.output_coefficients(state))
        for sweep in self.exp.sweeps:
            model = self.exp.forward.model(system, self.modes0, sweep.point, self.modal)
            self.counter[0] += 1
            out.append(sweep.residuals(sweep_features(model, voltage=sweep.voltage, band_hz=sweep.band_hz,
                                                      harmonics=self.exp.harmonics), PENALTY))
        return np.concatenate(out)

    def _state(self, bal, i):
        d = self.exp.data
        omega, U = 2 * np.pi * float(d.frequency_hz[i]), float(d.voltage[i])
        guesses = [self.states.get(i)]
        guesses.append(lambda: _on_data(bal, d, i, omega, U))
        guesses.append(lambda: self._stepped(bal, omega, U))
        for g in guesses:
            g = g() if callable(g) else g
            x = None if g is None else newton(bal, g, omega, U, self.counter)
            if x is not None:
                self.states[i] = x
                return x
        return None

    def _stepped(self, bal, omega, U, steps: int = 10):
        x = bal.linear_solution(omega=omega, voltage=U / steps)
        for u in np.linspace(U / steps, U, steps)[1:]:
            x = newton(bal, x, omega, u, self.counter)
            if x is None:
                return None
        return x


def newton(bal, x, omega: float, U: float, counter: list, max_iter: int = _NEWTON_MAX):
    """The state of the balance ``bal`` by Newton from x, or None: to a relative step of 1e-11,
    or to the rounding floor (a step below 1e-8 that no longer shrinks: an ill-conditioned
    balance, e.g. finite elements, stalls near 1e-10).  ``counter[0]`` counts the runs."""
    counter[0] += 1
    last = np.inf
    for _ in range(max_iter):
        dx = _solve(bal.jacobian(x, omega=omega, voltage=U), bal.residual(x, omega=omega, voltage=U))
        if dx is None or not np.all(np.isfinite(dx)):
            return None
        x = x - dx
        step = float(np.linalg.norm(dx)) / max(float(np.linalg.norm(x)), 1e-300)
        if step <= _NEWTON_TOL or (step <= _NEWTON_FLOOR and step >= 0.5 * last):
            return x
        last = step
    return None


def _solve(a, b):
    import scipy.sparse as sp

    try:
        if sp.issparse(a):
            from scipy.sparse.linalg import spsolve

            with np.errstate(all="ignore"):
                return spsolve(a.tocsc(), b)
        return np.linalg.solve(a, b)
    except (np.linalg.LinAlgError, RuntimeError):
        return None


def _on_data(bal, d: HarmonicData, i, omega, U):
    """The linear solution with its fundamental scaled and turned onto the measured one."""
    from ..mhb.output import harmonic_phasors

    x = np.array(bal.linear_solution(omega=omega, voltage=U), float)
    lin = harmonic_phasors(bal.output_coefficients(x))[1]
    if abs(lin) == 0:
        return x
    measured = d.amplitude[i, 1] * (np.exp(1j * d.phase[i, 1]) if np.isfinite(d.phase[i, 1]) else lin / abs(lin))
    rho = measured / lin
    Q = bal.coefficients(x)
    z = rho * (Q[1] - 1j * Q[2])
    Q[1], Q[2] = z.real, -z.imag
    return x


def _row_residuals(d: HarmonicData, i, record, c) -> np.ndarray:
    """The weighted residuals of row i (module docstring) from the output coefficients ``c`` of
    its state; PENALTY where there is no state."""
    from ..mhb.output import harmonic_phasors

    floor = 1e-9 * float(np.max(d.amplitude[:, 1])) + 1e-15
    out = []
    X = None if c is None else harmonic_phasors(c)

    def harmonic(k):
        A, se_a = d.amplitude[i, k], max(d.amplitude_se[i, k], floor)
        model = None if X is None else X[k]
        if "phase" not in record:
            out.append(PENALTY if model is None else (abs(model) - A) / se_a)
            return
        se = max(np.hypot(se_a, A * d.phase_se[i, k]) / np.sqrt(2.0), floor)
        if model is None:
            out.extend([PENALTY, PENALTY])
            return
        diff = model - A * np.exp(1j * d.phase[i, k])
        out.extend([diff.real / se, diff.imag / se])

    harmonic(1)
    if "mean" in record:
        out.append(PENALTY if X is None else (X[0].real - d.amplitude[i, 0]) / max(d.amplitude_se[i, 0], floor))
    for k in (2, 3):
        if str(k) in record:
            harmonic(k)
    return np.asarray(out, float)


def _system_at(space: ParameterSpace, values: dict) -> PiezoBeam:
    return space.system_at(space.values(np.array([values[n] for n in space.names]) / space.scale))
