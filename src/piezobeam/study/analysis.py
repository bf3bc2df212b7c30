"""Answers from a study's results: quantiles, Sobol indices, the best case under constraints."""

from __future__ import annotations

import operator
import re
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..results import new_axes
from .design import unit_problem

__all__ = ["sobol_indices", "SobolIndices", "quantiles", "best_case", "parse_constraint", "analyse",
           "StudyAnalysis", "QUANTILES"]

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
_OPS = {"<=": operator.le, ">=": operator.ge, "<": operator.lt, ">": operator.gt}


@dataclass(frozen=True)
class SobolIndices:
    """First-order and total Sobol indices of one output, with confidence intervals.

    Attributes
    ----------
    names : tuple of str
        The inputs.
    first, first_conf, total, total_conf : ndarray, shape (inputs,)
        S1, ST and the half-widths of their ``level`` bootstrap confidence intervals.
    level : float
    """

    names: tuple
    first: np.ndarray
    first_conf: np.ndarray
    total: np.ndarray
    total_conf: np.ndarray
    level: float = 0.95

    def to_dict(self) -> dict:
        return {n: {"S1": float(a), "S1_conf": float(b), "ST": float(c), "ST_conf": float(d)}
                for n, a, b, c, d in zip(self.names, self.first, self.first_conf, self.total, self.total_conf)}

    def plot(self, ax=None):
        """Bars of S1 and ST with their intervals; returns the Axes."""
        ax = new_axes(ax)
        x = np.arange(len(self.names))
        ax.bar(x - 0.2, self.first, 0.4, yerr=self.first_conf, capsize=3, label="first order S1")
        ax.bar(x + 0.2, self.total, 0.4, yerr=self.total_conf, capsize=3, label="total ST")
        ax.set_xticks(x, self.names, rotation=20, ha="right")
        ax.set_ylabel(f"Sobol index ({self.level:.0%} interval)")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.legend()
        return ax


def sobol_indices(names, values, *, level=0.95, resamples=200, seed=0) -> SobolIndices:
    """Sobol indices from the outputs of a Saltelli design (``method = "saltelli"``), via SALib.

    Parameters
    ----------
    names : sequence of str
        The inputs, in the design's order.
    values : array_like, shape (N (D + 2),)
        The output for every case of the design, in order.  Indices do not depend on the
        inputs' distributions' parametrisation: the design's unit-hypercube coordinates are
        used (each input's inverse CDF is a monotone map).

    Raises
    ------
    ValueError
        If some value is NaN, all values are equal, or the length does not fit a Saltelli design.
    """
    from SALib.analyze import sobol

    Y = np.asarray(values, float)
    d = len(names)
    if Y.size % (d + 2) or not np.all(np.isfinite(Y)):
        raise ValueError("some cases have no value (invalid or failed)")
    if np.ptp(Y) == 0:
        raise ValueError("the output is constant")
    r = sobol.analyze(unit_problem(names), Y, calc_second_order=False, num_resamples=resamples,
                      conf_level=level, seed=seed)
    first, first_conf, total, total_conf = (np.asarray(r[k], float) for k in ("S1", "S1_conf", "ST", "ST_conf"))
    return SobolIndices(tuple(names), first, first_conf, total, total_conf, level=level)


def quantiles(values, q=QUANTILES) -> dict:
    """Quantiles, mean and count of the finite values."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"count": 0}
    return {"count": int(v.size), "mean": float(v.mean()), "std": float(v.std()),
            **{f"q{100 * p:g}": float(x) for p, x in zip(q, np.quantile(v, q))}}


def parse_constraint(text: str, variables, where: str = "report.constraints"):
    """``(name, operator, limit)`` from ``"response_peak_strain <= 1e-4"``."""
    m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|<|>)\s*(\S+)\s*", str(text))
    if m is None:
        raise ConfigError(where, f"expected 'VARIABLE <= LIMIT', got {text!r}")
    name, op, limit = m.groups()
    if name not in variables:
        raise ConfigError(where, f"unknown variable {name!r}; expected one of {', '.join(variables)}")
    try:
        return name, op, float(limit)
    except ValueError:
        raise ConfigError(where, f"the limit {limit!r} is not a number") from None


def best_case(ds, objective: str, constraints=(), maximize=True, variables=None):
    """The case with the largest (or smallest) ``objective`` among the valid cases meeting ``constraints``.

    Returns ``None`` when no computed case meets them, else ``{"case", "inputs", "outputs"}``
    (``outputs``: the values of ``variables``, default every float variable).
    """
    ok = ds["computed"].values & ~ds["invalid"].values & np.isfinite(ds[objective].values)
    for name, op, limit in constraints:
        v = ds[name].values
        ok &= np.isfinite(v) & _OPS[op](v, limit)
    if not ok.any():
        return None
    y = np.where(ok, ds[objective].values, -np.inf if maximize else np.inf)
    i = int(np.argmax(y) if maximize else np.argmin(y))
    inputs = {ds[c].attrs.get("path", c): float(ds[c].values[i]) for c in ds.coords if c != "case"}
    if variables is None:
        variables = [v for v in ds.data_vars if ds[v].dims == ("case",) and ds[v].dtype.kind == "f"]
    outputs = {v: float(ds[v].values[i]) for v in variables}
    return {"case": i, "inputs": inputs, "outputs": outputs}


@dataclass(frozen=True)
class StudyAnalysis:
    """What ``--report`` states: per output its quantiles and Sobol indices; the best case."""

    quantiles: dict
    sobol: dict
    sobol_message: str
    best: dict | None
    objective: dict | None
    computed: int
    invalid: int
    cases: int

    def to_dict(self) -> dict:
        return {"quantiles": self.quantiles, "sobol": {k: v.to_dict() for k, v in self.sobol.items()},
                "sobol_message": self.sobol_message, "best": self.best, "objective": self.objective,
                "computed": self.computed, "invalid": self.invalid, "cases": self.cases}


def objective_of(study, variables):
    """``{"variable", "maximize", "constraints"}`` from the study's [report] table, or None."""
    report = study.report
    keys = [k for k in ("maximize", "minimize") if k in report]
    if len(keys) > 1:
        raise ConfigError("report.minimize", "give either maximize or minimize")
    if not keys:
        return None
    name = report[keys[0]]
    if name not in variables:
        raise ConfigError(f"report.{keys[0]}", f"unknown variable {name!r}; expected one of {', '.join(variables)}")
    raw = report.get("constraints", [])
    if not isinstance(raw, list):
        raise ConfigError("report.constraints", "expected an array of strings")
    constraints = [parse_constraint(c, variables, f"report.constraints[{k}]") for k, c in enumerate(raw)]
    return {"variable": name, "maximize": keys[0] == "maximize", "constraints": constraints}


def analyse(study, ds) -> StudyAnalysis:
    """Quantiles of every output, Sobol indices (for a Saltelli design) and the best case."""
    variables = list(study.variables())
    objective = objective_of(study, variables)
    computed = ds["computed"].values
    valid = computed & ~ds["invalid"].values
    q = {v: quantiles(ds[v].values[valid]) for v in variables}
    sobol, message = {}, ""
    if study.design.method != "saltelli":
        message = "Sobol indices need method = \"saltelli\""
    elif not computed.all():
        message = "Sobol indices need every case computed"
    else:
        skipped = []
        for v in variables:
            try:
                sobol[v] = sobol_indices(study.input_names, ds[v].values, seed=study.design.seed)
            except ValueError as err:
                skipped.append(f"{v} ({err})")
        if skipped:
            message = f"no Sobol indices for {'; '.join(skipped)}"
    best = None
    if objective is not None:
        best = best_case(ds, objective["variable"], objective["constraints"], objective["maximize"], variables)
    return StudyAnalysis(quantiles=q, sobol=sobol, sobol_message=message, best=best, objective=objective,
                         computed=int(computed.sum()), invalid=int((computed & ds["invalid"].values).sum()),
                         cases=int(computed.size))
