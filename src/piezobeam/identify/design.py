"""Which experiment determines which parameter: ranking candidates by expected standard errors.

A candidate (a layout, mode, point, voltages, frequencies, the harmonics recorded) becomes an
:class:`.experiments.Experiment` on the Ritz model of its mode (eq. (26) with every term, so
the mean and 2 Omega of an asymmetric layout are resolved) whose data are its own nominal
states, stepped up in voltage as the experiment does.  The Jacobian J of the joint fit's
weighted residuals there (:func:`.statistics.central_jacobian` in the fit's dimensionless
x) is analysed as a fit's is (:func:`.core.covariance`): the expected standard errors are
those a fit of these data would report, ``inf`` in the null space.  The standard error of a
harmonic component is sqrt(floor^2 + (relative |X_k|)^2) (both components with the phase
recorded, else the amplitude).  Candidates rank by their largest relative standard error
(against the nominal value, or the natural scale where it is zero).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import PiezobeamError, SolverError
from ..results import ResultMixin, Status, new_axes
from ..system import PiezoBeam
from .candidates import RECORDS, Candidate, default_candidates, layout, read_candidates
from .core import covariance
from .experiments import Experiment, _Setup, newton
from .observations import HarmonicData
from .observations import readonly as _ro
from .parameters import ParameterSpace, check_names, number, with_value
from .problem import fitted_material_name
from .statistics import central_jacobian

__all__ = ["Candidate", "CandidateScore", "DesignResult", "design_experiment", "default_candidates",
           "read_candidates", "RECORDS", "layout"]

_NEWTON_MAX = 40
_FD_STEP = 1e-5


@dataclass(frozen=True, eq=False)
class CandidateScore:
    """Expected standard errors of one candidate (module docstring).

    ``stderr``, ``relative`` (to |``nominal``|, or the natural scale where it is zero) and
    ``nominal`` by name, SI (inf: not determined by this experiment); ``singular_values`` and
    ``rank`` of the weighted, column-scaled Jacobian; ``peak_strain`` estimated from the
    fundamental; ``prediction`` the recorded scalars at the nominal parameters (per state
    |H_1|, then the phase, mean, 2 and 3 Omega as recorded), m or rad.
    """

    candidate: Candidate
    stderr: MappingProxyType
    relative: MappingProxyType
    nominal: MappingProxyType
    observations: int
    singular_values: np.ndarray
    rank: int
    natural_frequency_hz: float
    peak_strain: float
    prediction: np.ndarray = field(default_factory=lambda: np.zeros(0))
    success: bool = True
    message: str = ""

    @property
    def worst(self) -> float:
        """The largest relative standard error of the named parameters (inf if any undetermined)."""
        return max(self.relative.values()) if self.success else np.inf

    def to_dict(self) -> dict:
        """JSON-ready; ``rank`` is set to the ranking position by :meth:`DesignResult.to_dict`,
        ``information_rank`` is the numerical rank of the Fisher information."""
        return {"name": self.candidate.name, "rank": None, "description": self.candidate.describe(),
                "stderr": dict(self.stderr), "relative_stderr": dict(self.relative),
                "nominal": dict(self.nominal), "observations": self.observations,
                "singular_values": [float(v) for v in self.singular_values], "information_rank": self.rank,
                "natural_frequency_hz": self.natural_frequency_hz, "peak_strain": self.peak_strain,
                "success": self.success, "message": self.message}


@dataclass(frozen=True, eq=False)
class DesignResult(ResultMixin):
    """Result of :func:`design_experiment`: ``scores`` best first (smallest largest relative
    standard error), ``best`` the best candidate per name; ``noise``, ``noise_floor`` (m) of a
    recorded harmonic component, ``harmonics`` H; ``nfev`` Newton runs over all candidates.
    """

    names: tuple
    scores: tuple
    noise: float
    noise_floor: float
    harmonics: int
    success: bool
    message: str
    nfev: int = 0
    best: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    _counters = ("nfev",)

    @property
    def status(self) -> Status:
        """NO_SOLUTION when a candidate failed (an unstable state, or a branch that ends)."""
        return Status.of(self.success, Status.NO_SOLUTION)

    def to_dict(self) -> dict:
        return {"names": list(self.names), "status": self.status.value, "noise": self.noise,
                "noise_floor_m": self.noise_floor,
                "harmonics": self.harmonics,
                "ranking": [{**s.to_dict(), "rank": i} for i, s in enumerate(self.scores, 1)],
                "best": dict(self.best),
                "success": self.success, "message": self.message, "nfev": self.nfev}

    def summary(self) -> str:
        """Deprecated: :func:`piezobeam.identify.explain` of the result."""
        from .explain import deprecated_summary

        return deprecated_summary(self)

    def plot(self, ax=None):
        """Relative standard error of each parameter per candidate (log scale, bars); returns the Axes."""
        ax = new_axes(ax, size=(8, 0.35 * len(self.scores) + 1.5))
        y = np.arange(len(self.scores))
        h = 0.8 / len(self.names)
        for j, n in enumerate(self.names):
            vals = np.array([s.relative[n] for s in self.scores], float)
            shown = np.where(np.isfinite(vals), vals, np.nan)
            ax.barh(y + j * h, shown, height=h, label=n)
            for yi, ok in zip(y, [s.success for s in self.scores]):
                if not np.isfinite(vals[yi]):
                    ax.text(0.01, yi + j * h, f"{n}: {'not determined' if ok else 'failed'}", va="center",
                            fontsize=7, transform=ax.get_yaxis_transform())
        ax.set_xscale("log")
        ax.axvline(0.5, color="k", lw=0.8, ls="--")
        ax.set_yticks(y + 0.4 - h / 2)
        ax.set_yticklabels([s.candidate.name for s in self.scores], fontsize=7)
        ax.set_ylim(len(self.scores) - 1 + 0.8 - h / 2, -0.5)  # best on top; rows without bars kept
        ax.set_xlabel("expected relative standard error")
        ax.legend(fontsize=7)
        return ax


def design_experiment(system: PiezoBeam, names, *, candidates=None, noise: float = 0.01,
                      noise_floor: float = 1e-8, nominal: dict | None = None, material: str | None = None,
                      harmonics: int = 3, rtol: float = 1e-6) -> DesignResult:
    """Rank candidate experiments by the expected standard errors of ``names``.

    Parameters
    ----------
    system : PiezoBeam
        Nominal parameters, the layout candidates start from, the convention.
    names : sequence of str or str
        Parameters to determine (as for :func:`~piezobeam.identify.fit`); the others are held.
    candidates : sequence of Candidate, optional
        Default :func:`default_candidates`.
    noise, noise_floor : float
        Relative and absolute (m) standard deviation of a recorded harmonic component.
    nominal : dict, optional
        name -> value (SI) replacing the system's: where the information is computed (Table 2's
        E_c^(1), d31^(1) are no such point for an asymmetric layout: docs/identification.md).
    material : str, optional
        Default the only piezoelectric material.
    harmonics, rtol : int, float
        H of the balance (>= 3 resolves 2 and 3 Omega); the rank tolerance (as the fit's).

    Returns
    -------
    DesignResult

    Examples
    --------
    The symmetric layout against the bottom patch shifted by 20 mm, recording 2 Omega, at
    weak-field values of E_c^(1) and d31^(1):

    >>> from piezobeam.system import default_system
    >>> rec = ("amplitude", "2")
    >>> sym = Candidate("symmetric", voltages=(50.0, 100.0), record=rec)
    >>> shifted = Candidate("shifted 20 mm", shift=0.020, voltages=(50.0, 100.0), record=rec)
    >>> r = design_experiment(default_system(), ["d31_1"], candidates=[sym, shifted],
    ...                       nominal={"youngs_modulus_1": 6.67e13, "d31_1": 2.1e-7})
    >>> r.best["d31_1"], [s.candidate.name for s in r.scores]
    ('shifted 20 mm', ['shifted 20 mm', 'symmetric'])
    """
    names = check_names(names)
    noise, noise_floor = number(noise, "noise", "non-negative"), number(noise_floor, "noise_floor", "non-negative")
    if noise == 0 and noise_floor == 0:
        raise PiezobeamError("noise: give a relative noise or a noise floor above zero")
    if not (isinstance(harmonics, (int, np.integer)) and harmonics >= 3):
        raise PiezobeamError(f"harmonics: expected an integer >= 3 (2 and 3 Omega resolved), got {harmonics!r}")
    material = fitted_material_name(system, material)
    system = _at_nominal(system, material, nominal)
    candidates = default_candidates(system) if candidates is None else tuple(candidates)
    if not candidates:
        raise PiezobeamError("no candidate experiments")
    counter = [0]
    scores = [_score(system, material, names, c, noise, noise_floor, harmonics, rtol, counter)
              for c in candidates]
    scores.sort(key=lambda s: (not s.success, s.worst, s.candidate.name))
    best = {}
    for n in names:
        fin = [s for s in scores if s.success and np.isfinite(s.relative[n])]
        best[n] = min(fin, key=lambda s: s.relative[n]).candidate.name if fin else None
    failed = [s for s in scores if not s.success]
    message = "; ".join(f"{s.candidate.name}: {s.message}" for s in failed)
    return DesignResult(names, tuple(scores), noise, noise_floor, int(harmonics), not failed, message,
                        counter[0], MappingProxyType(best))


def _at_nominal(system, material, nominal):
    """The system with the ``nominal`` values; names and numbers checked."""
    for name, value in (nominal or {}).items():
        check_names([name])
        system = with_value(system, material, name, number(value, f"nominal: {name}"))
    return system


def _score(system, material, names, cand, noise, floor, H, rtol, counter) -> CandidateScore:
    """The candidate as an :class:`.experiments.Experiment` whose data are its nominal states:
    the Fisher information is that of the joint fit's weighted residuals there."""
    from ..mhb import Balance
    from ..mhb.models import ritz_model
    from ..mhb.output import harmonic_phasors
    from ..modal import exact_modes
    from ..rom import reduced_model

    variant = layout(system, cand)
    k = cand.mode - 1
    modal = exact_modes(variant, cand.mode)
    point = cand.point if cand.point is not None else (variant.measurement_point
                                                        if variant.measurement_point is not None
                                                        else 0.925 * variant.beam.length)
    variant.check_point(point, f"candidate {cand.name!r}: point")
    rom = reduced_model(variant, modes=[k], modal=modal)
    f_nat = float(np.sqrt(rom.stiffness[0, 0] / rom.mass[0, 0])) / (2 * np.pi)
    freqs = (np.asarray(cand.frequencies_hz, float) if cand.frequencies_hz is not None
             else f_nat * np.asarray(cand.frequency_ratios, float))
    probe = ParameterSpace.build(variant, material, names, 1e-4, 2 * np.pi * f_nat)
    bal = Balance(ritz_model(rom, point=point), H)  # the joint fit's 'ritz' forward model on this rom
    try:
        rows, states, unstable = _stepped_states(bal, np.asarray(sorted(cand.voltages), float), freqs, counter)
    except SolverError as err:
        return _failed(cand, names, probe, f_nat, str(err))
    if unstable:
        f, u = unstable[0]
        return _failed(cand, names, probe, f_nat, f"{len(unstable)} of {len(states)} states are unstable "
                       f"(cannot be measured), e.g. at {f:.5g} Hz, {u:g} V")
    X = harmonic_phasors(np.array([bal.output_coefficients(s) for s in states]))
    data = _nominal_data(X, rows, point, noise, floor)
    setup = _Setup(Experiment(cand.name, variant, data, "ritz", (cand.mode,), H, cand.record, material),
                   names, {}, False, counter, modal)
    space = setup.space

    def residuals(x):  # Newton from the nominal states each time: no drift between the differences
        setup.states.update(enumerate(states))
        return setup.residuals(dict(zip(space.names, x * space.scale)))

    J = central_jacobian(residuals, space.x0, *space.x_bounds, step=_FD_STEP)
    cov = covariance(J, np.zeros(0), rtol, sigma2=1.0)  # residuals in standard errors
    se = np.where(cov.determined, cov.stderr * space.scale, np.inf)
    ref = np.where(space.start != 0, np.abs(space.start), space.scale)
    stderr, relative, nominal = ({n: float(v) for n, v in zip(space.names, a)} for a in (se, se / ref, space.start))
    return CandidateScore(cand, MappingProxyType(stderr), MappingProxyType(relative),
                          MappingProxyType(nominal), int(J.shape[0]), _ro(cov.data.singular_values), cov.data.rank,
                          f_nat, setup.strain, _ro(_recorded(X, cand.record)))


def _failed(cand, names, space, f_nat, message):
    inf = MappingProxyType({n: np.inf for n in names})
    nominal = MappingProxyType({n: float(v) for n, v in zip(space.names, space.start)})
    return CandidateScore(cand, inf, inf, nominal, 0, _ro(np.zeros(len(names))), 0, f_nat, np.nan,
                          _ro(np.zeros(0)), False, message)


def _stepped_states(bal, voltages, frequencies_hz, counter):
    """The states at every (f, U0), U0 stepped up from the linear solution at each frequency (as
    the experiment does); the (f, U0) of each state and those that are unstable (Hill's method:
    an exponent with Re > 1e-10 Omega)."""
    from ..mhb.hill import floquet_exponents

    rows, states, unstable = [], [], []
    grid = np.union1d(voltages, np.linspace(0, voltages.max(), 21)[1:])
    for f in frequencies_hz:
        omega = 2 * np.pi * float(f)
        x, last = bal.linear_solution(omega=omega, voltage=grid[0]), grid[0]
        for u in grid:
            x, last = _step(bal, x, omega, last, u, counter), u
            if u in voltages:
                rows.append((float(f), float(u)))
                states.append(x)
                lam = floquet_exponents(bal, bal.jacobian(x, omega=omega, voltage=u), omega=omega)
                if np.nanmax(lam.real) > 1e-10 * omega:
                    unstable.append((float(f), float(u)))
    return rows, states, unstable


def _step(bal, x, omega, u0, u1, counter, depth=0):
    """The state at u1 from the one at u0, halving the voltage step where Newton fails."""
    found = newton(bal, x, omega, u1, counter, _NEWTON_MAX)
    if found is not None:
        return found
    if depth >= 6:
        raise SolverError(f"the stepped branch ends between {u0:.4g} and {u1:.4g} V at "
                          f"{omega / (2 * np.pi):.5g} Hz (a fold, or the balance does not converge)")
    mid = 0.5 * (u0 + u1)
    return _step(bal, _step(bal, x, omega, u0, mid, counter, depth + 1), omega, mid, u1, counter, depth + 1)


def _nominal_data(X, rows, point, noise, floor) -> HarmonicData:
    """The phasors X (n, H+1) of the states at ``rows`` (f, U0) as a harmonics table whose
    standard error of a harmonic component is sqrt(floor^2 + (noise |X_k|)^2) (the phase's that
    over |X_k|)."""
    amplitude = np.concatenate([X[:, :1].real, np.abs(X[:, 1:])], axis=1)
    se = np.hypot(floor, noise * np.abs(X))
    phase = np.concatenate([np.full((len(X), 1), np.nan), np.angle(X[:, 1:])], axis=1)
    f, u = np.array(rows).T
    return HarmonicData(u, f, np.full(len(X), point), amplitude, se, phase, se / np.maximum(np.abs(X), 1e-300),
                        "<nominal>", np.arange(1, len(X) + 1))


def _recorded(X, record) -> np.ndarray:
    """Per state |X_1|, then as recorded the phase, the mean, 2 and 3 Omega (components with the
    phase, else amplitudes), m or rad."""
    out = []
    for x in X:
        out += [abs(x[1])] + ([np.angle(x[1])] if "phase" in record else [])
        out += [x[0].real] if "mean" in record else []
        for k in (2, 3):
            if str(k) in record:
                out += [x[k].real, x[k].imag] if "phase" in record else [abs(x[k])]
    return np.array(out, float)
