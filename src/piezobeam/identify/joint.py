"""Several experiments, one material: every harmonic observable in one least-squares problem.

The experiments (:mod:`piezobeam.identify.experiments`: a system, its measured harmonics and
a forward model each) are fitted together; the residuals are their weighted residuals side
by side, so the cost is chi^2 with the noise the records carry.  The parameters: material
ones shared by every experiment (``shared``), damping and a frequency scale per experiment
(``separate``, labelled ``alpha[NAME]``).  Jacobian by
:func:`~piezobeam.identify.statistics.central_jacobian`; the least squares, covariance and
verdicts are the single fit's (:mod:`piezobeam.identify.core`), with the chi-square test.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np
from scipy import stats

from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from .coefficients import MATERIAL_PARAMETERS
from .core import best_of, covariance, estimates, solve
from .experiments import FORWARD_MODELS, PENALTY, Experiment, _Setup, _system_at
from .goodness import LEVEL, interval_quantile
from .parameters import FREQUENCY_SCALE, UNITS, check_names, start_points
from .statistics import central_jacobian

__all__ = ["Experiment", "JointFitResult", "fit_experiments", "FORWARD_MODELS"]

_FD_STEP = 1e-5


@dataclass(frozen=True, eq=False)
class JointFitResult(ResultMixin):
    """Result of :func:`fit_experiments`.

    Attributes
    ----------
    labels : tuple of str
        Shared names, then ``NAME[EXPERIMENT]`` for the separate ones.
    parameters : mapping
        label -> :class:`~piezobeam.identify.result.Estimate`.
    experiments : tuple of dict
        Per experiment ``name``, ``model``, ``modes``, ``harmonics``, ``record``,
        ``observations``, ``chi2``, ``rms`` (of its weighted residuals).
    chi2, dof, p_value, consistent
        The chi-square test against the noise of the records (consistent: p >= 0.01).
    rank, singular_values, correlation
        The identifiability analysis (correlation NaN where not determined individually).
    systems : tuple of PiezoBeam
        Every experiment's system at the fitted values.
    nfev, newton : int
        Residual evaluations; Newton runs on the balance.
    """

    labels: tuple
    parameters: MappingProxyType
    experiments: tuple
    chi2: float
    dof: int
    p_value: float
    consistent: bool
    rank: int
    singular_values: np.ndarray
    correlation: np.ndarray
    residuals: np.ndarray
    systems: tuple = field(repr=False, default=())
    success: bool = True
    message: str = ""
    nfev: int = 0
    newton: int = 0
    inputs: MappingProxyType = field(repr=False, default_factory=lambda: MappingProxyType({}))

    _counters = ("nfev", "newton")

    @property
    def identifiable(self) -> tuple:
        return tuple(n for n, e in self.parameters.items() if e.identifiable)

    @property
    def values(self) -> dict:
        """label -> fitted value, SI."""
        return {n: e.value for n, e in self.parameters.items()}

    def held_fit(self, label: str, value: float, start=None, starts: int = 1, *, tolerance: float | None = None):
        """chi^2 with ``label`` held at ``value``, the others re-fitted (from ``start``, a dict of
        label -> value, else from this fit's values; ``tolerance`` default the fit's), and their
        solution (a profile's point)."""
        i = dict(self.inputs)
        if len(self.parameters) == 1:  # nothing left to fit: the cost at the value
            p = _JointProblem(i["experiments"], i["shared"], i["separate"], {}, i["calibrate_frequency"], {})
            r = p.residuals(np.array([value]) / p.scale)
            return float(r @ r), {}
        start = {k: v for k, v in (start or self.values).items() if k != label}
        sub = fit_experiments(i["experiments"], i["shared"], i["separate"], start=start,
                              calibrate_frequency=i["calibrate_frequency"], starts=starts, rtol=i["rtol"],
                              tolerance=i["tolerance"] if tolerance is None else tolerance, hold={label: value})
        return sub.chi2, sub.values

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict:
        """JSON-ready (docs/json.md, ``identify --experiments``)."""
        keys = ("parameters", "identifiable", "chi2", "dof", "p_value", "consistent", "rank", "singular_values",
                "correlation", "success", "status", "message", "nfev", "newton")
        return json_value({"experiments": [dict(e) for e in self.experiments], **{k: getattr(self, k) for k in keys},
                           "parameters": dict(self.parameters)})

    def summary(self) -> str:
        """Deprecated: :func:`piezobeam.identify.explain` of the result."""
        from .explain import deprecated_summary

        return deprecated_summary(self)

    def plot(self, ax=None):
        """Weighted residuals of every observation, coloured by experiment; returns the Axes."""
        ax = new_axes(ax, size=(7, 3.5))
        start = 0
        for e in self.experiments:
            n = e["observations"]
            ax.plot(np.arange(start, start + n), self.residuals[start:start + n], ".", label=e["name"])
            start += n
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xlabel("observation")
        ax.set_ylabel("(model - data) / standard error")
        ax.legend(fontsize=7)
        return ax


def fit_experiments(experiments, shared=("youngs_modulus_2", "d31_2"), separate=(), *, start=None,
                    calibrate_frequency=False, starts=1, seed=0, rtol=1e-6, tolerance=1e-10,
                    max_nfev=None, hold=None) -> JointFitResult:
    """Fit the parameters of one material to several experiments at once (module docstring).

    Parameters
    ----------
    experiments : sequence of Experiment
    shared, separate : sequence of str or str
        Material parameters shared by every experiment; ``alpha``, ``beta`` per experiment.
    start : dict, optional
        label (``d31_1``, ``alpha[NAME]``, or a bare separate name for every experiment) ->
        starting value, SI; default each experiment's system.
    calibrate_frequency : bool
        Also fit a frequency scale per experiment (``frequency_scale[NAME]``).
    starts, seed, rtol, tolerance, max_nfev
        As for :func:`~piezobeam.identify.fit`.
    hold : dict, optional
        label -> value (SI) held, not fitted (a profile's grid point).

    Returns
    -------
    JointFitResult
    """
    shared = _names(shared, MATERIAL_PARAMETERS, "shared")
    separate = _names(separate, ("alpha", "beta"), "separate") if separate else ()
    experiments = tuple(experiments)
    if not experiments or not all(isinstance(e, Experiment) for e in experiments):
        raise PiezobeamError("experiments: expected one or more Experiment objects")
    names = [e.name for e in experiments]
    if len(set(names)) != len(names):
        raise PiezobeamError(f"experiment names must differ, got {', '.join(names)}")
    options = dict(shared=shared, separate=separate, calibrate_frequency=bool(calibrate_frequency), rtol=rtol,
                   tolerance=tolerance)
    problem = _JointProblem(experiments, shared, separate, dict(start or {}), calibrate_frequency, dict(hold or {}))
    result = problem.solve(int(starts), seed, rtol, tolerance, max_nfev)
    return replace(result, inputs=MappingProxyType({"experiments": experiments, **options}))


def _names(names, allowed, what):
    out = check_names(names)
    bad = [n for n in out if n not in allowed]
    if bad:
        raise PiezobeamError(f"{what}: {', '.join(bad)} cannot be {what}; expected some of {', '.join(allowed)}")
    return out


class _JointProblem:
    def __init__(self, experiments, shared, separate, start, calibrate, hold):
        self.counter, self.nfev = [0], 0
        local = shared + separate
        self.labels, self.owner, self.base = [], [], []
        for n in shared:
            self._add(n, n, None)
        for j, e in enumerate(experiments):
            for n in separate + ((FREQUENCY_SCALE,) if calibrate else ()):
                self._add(f"{n}[{e.name}]", n, j)
        bad = set(hold) - set(self.labels)
        if bad:
            raise PiezobeamError(f"hold: {', '.join(sorted(bad))} not a parameter of this fit")
        self.held = {(b, o): float(hold[lab]) for lab, b, o in zip(self.labels, self.base, self.owner) if lab in hold}
        keep = [i for i, lab in enumerate(self.labels) if lab not in hold]
        if not keep:
            raise PiezobeamError("hold: every parameter held; nothing to fit")
        self.labels, self.base, self.owner = ([v[i] for i in keep] for v in (self.labels, self.base, self.owner))
        start = {k: v for k, v in start.items() if k not in hold}
        unknown = set(start) - set(self.labels) - set(separate)
        if unknown:
            raise PiezobeamError(f"start: {', '.join(sorted(unknown))} not fitted (fitted: {', '.join(self.labels)})")
        self.setups = []
        for j, e in enumerate(experiments):
            mine = {n: start[n] for n in local if n in start}
            mine.update({b: start[lab] for lab, b, o in zip(self.labels, self.base, self.owner)
                         if o == j and lab in start})
            self.setups.append(_Setup(e, local, mine, calibrate, self.counter))
        scale, start_v, lo, hi = [], [], [], []
        for b, o in zip(self.base, self.owner):
            space = self.setups[0 if o is None else o].space
            i = space.names.index(b)
            scale.append(space.scale[i]), start_v.append(space.start[i])
            lo.append(space.lower[i]), hi.append(space.upper[i])
        self.scale, self.start = np.array(scale), np.array(start_v)
        self.lower, self.upper = np.array(lo) / self.scale, np.array(hi) / self.scale
        self.sizes = [0] * len(self.setups)

    def _add(self, label, base, owner):
        self.labels.append(label), self.base.append(base), self.owner.append(owner)

    def values(self, x, j) -> dict:
        """Local values (SI by name) of experiment j at global x."""
        space = self.setups[j].space
        out = dict(zip(space.names, space.start))
        out.update({b: v for (b, o), v in self.held.items() if o is None or o == j})
        for v, b, o in zip(np.asarray(x) * self.scale, self.base, self.owner):
            if o is None or o == j:
                out[b] = float(v)
        return out

    def residuals(self, x) -> np.ndarray:
        self.nfev += 1
        parts = [s.residuals(self.values(x, j)) for j, s in enumerate(self.setups)]
        self.sizes = [p.size for p in parts]
        return np.concatenate(parts)

    def jacobian(self, x) -> np.ndarray:
        return central_jacobian(self.residuals, x, self.lower, self.upper, step=_FD_STEP)

    def solve(self, starts, seed, rtol, tolerance, max_nfev) -> JointFitResult:
        self.nfev = 0
        x0 = self.start / self.scale
        runs = []
        for x in start_points(self.base, x0, (self.lower, self.upper), max(starts, 1), seed):
            for s in self.setups:
                s.states.clear()
            runs.append(solve(self.residuals, self.jacobian, x, (self.lower, self.upper), tolerance=tolerance,
                              max_nfev=max_nfev or 30 + 10 * x.size))
        best = best_of(runs)
        J = self.jacobian(best.x)
        r = self.residuals(best.x)  # last: the states and sizes of the solution
        return self._result(best, r, J, rtol)

    def _result(self, best, r, J, rtol) -> JointFitResult:
        cov = covariance(J, r, rtol, sigma2=1.0)  # residuals in standard errors
        chi2, dof = float(r @ r), int(r.size - cov.data.rank)
        p = float(stats.chi2.sf(chi2, dof)) if dof > 0 else float("nan")
        consistent = bool(dof > 0 and p >= LEVEL)
        units = [UNITS[b] for b in self.base]
        est = estimates(self.labels, units, best.x * self.scale, self.start, cov.stderr * self.scale,
                        cov.determined, [True] * len(self.labels), interval_quantile(dof, True), consistent)
        experiments, start = [], 0
        for s, n in zip(self.setups, self.sizes):
            part = r[start:start + n]
            start += n
            experiments.append(MappingProxyType({
                "name": s.exp.name, "model": s.exp.model, "modes": list(s.exp.modes), "harmonics": s.exp.harmonics,
                "record": list(s.exp.observed), "observations": int(n), "chi2": float(part @ part),
                "rms": float(np.sqrt(np.mean(part**2)))}))
        systems = tuple(_system_at(s.space, self.values(best.x, j)) for j, s in enumerate(self.setups))
        failed = int(np.sum(r == PENALTY))
        success = bool(best.success) and failed == 0
        message = best.message + (f"; {failed} observation(s) without a steady state" if failed else "")
        return JointFitResult(tuple(self.labels), MappingProxyType(est), tuple(experiments), chi2, dof, p,
                              consistent, int(cov.data.rank), cov.data.singular_values,
                              cov.correlation, r,
                              systems, success, message, int(self.nfev), int(self.counter[0]))


