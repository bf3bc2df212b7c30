"""From the final least-squares solution to a FitResult: statistics and identifiability."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .core import covariance, estimates
from .explain import describe, suggestions
from .goodness import GoodnessOfFit, goodness_of_fit, interval_quantile
from .parameters import FREQUENCY_SCALE, UNITS
from .problem import Problem
from .result import Calibration, Combination, FitResult
from .statistics import central_jacobian, irls_weights, subspaces

__all__ = ["summarise"]


def summarise(run, sub, best, x_full, rtol, cal_mode, calibrated, start_costs,
              others=()) -> FitResult:
    """The FitResult of a finished fit: ``sub`` the space of the final solve, ``best`` its run,
    ``x_full`` the solution in the space of every requested parameter, ``others`` the
    (x_full, cost) of the other starts; statistics per :mod:`.statistics` and :mod:`.core`.
    """
    problem, space = run.problem, run.space
    fun = run.residual_function(space)
    J = run.jacobian_function(space)(x_full)
    r = fun(x_full)
    w = np.sqrt(irls_weights(r, run.loss, run.f_scale))
    rw = r * w
    structural = subspaces(problem.structural_rows(space, x_full)[0], 1e-8).determined
    stats = covariance(J * w[:, None], rw, rtol, None if run.noise is None else run.noise**2, structural)
    data, cov, sigma2, determined = stats.data, stats.matrix, stats.sigma2, stats.determined
    gof = _goodness(problem, rw, data.rank, run.noise)
    values = space.values(x_full)
    fitted = np.array([n in sub.names or not np.isclose(v, v0, rtol=1e-12, atol=0)
                       for n, v, v0 in zip(space.names, x_full * space.scale, space.start)])
    quantile = interval_quantile(r.size - data.rank, run.noise is not None)
    params = estimates(space.names, [UNITS[n] for n in space.names], [values[n] for n in space.names],
                       space.start, stats.stderr * space.scale, determined, fitted, quantile, gof.consistent)
    identifiable = np.array([params[n].identifiable for n in space.names])
    rows_at, labels_at = problem.structural_rows(space, x_full, generic=False)
    combos = _combinations(data, space, rows_at, labels_at, sigma2)
    derived = _derived(problem, space, x_full, data, cov)
    fitted_system = space.system_at(values)
    s_err = params[FREQUENCY_SCALE].stderr if FREQUENCY_SCALE in params else None
    cal = calibration(problem, cal_mode, values[FREQUENCY_SCALE], s_err, calibrated)
    predictions = tuple(problem.predictions(space, x_full))
    names_bad = [n for n, ok in zip(space.names, determined) if not ok]
    alternatives = _alternatives(space, x_full, float(best.cost), others, sigma2)
    result = FitResult(
        parameters=params,
        correlation=stats.correlation,
        singular_values=data.singular_values, rank=data.rank, rank_tolerance=rtol,
        scales=dict(zip(space.names, space.scale)),
        identifiable=tuple(n for n, ok in zip(space.names, identifiable) if ok),
        combinations=combos, derived=derived,
        cost=float(best.cost), nfev=int(run.nfev), success=bool(best.success),
        message=str(best.message), residuals=r, residual_kind=problem.residual_kind,
        loss=run.loss, convention=problem.system.convention, material=problem.material,
        system=fitted_system, curves=problem.curves, predictions=predictions,
        calibration=cal,
        warnings=tuple(_warnings(params, names_bad, predictions, best, stats.correlation, space)
                       + _data_warnings(problem.curves) + _verdict_warnings(params, gof)
                       + list(_alternative_warnings(alternatives, problem))),
        alternatives=tuple(alternatives),
        suggestions=tuple(suggestions(names_bad, problem.templates.modes,
                                      {c.kind for c in problem.curves})
                          + _verdict_suggestions(params, gof)),
        start_costs=start_costs, goodness_of_fit=gof,
        context={"modal": problem.modal, "solver": problem.forward.solver},
    )
    return result


def _goodness(problem, rw, rank, noise) -> GoodnessOfFit:
    """The goodness-of-fit tests on the (loss-weighted) residuals, curve by curve."""
    lengths = [len(c) for c in problem.curves]
    groups = np.split(rw, np.cumsum(lengths)[:-1])
    dens = np.split(problem.denominators, np.cumsum(lengths)[:-1])
    return goodness_of_fit(groups, rank, [c.abscissa[0] for c in problem.curves],
                           [c.amplitude for c in problem.curves], dens, noise)


def _data_warnings(curves) -> list[str]:
    """Data that carry no information on the parameters whatever the fit says."""
    if all(np.all(c.voltage == 0) for c in curves):
        return ["every measured voltage is zero: the model's response is zero whatever the "
                "parameters, so the data determine none of them"]
    if all(np.all(c.amplitude == 0) for c in curves):
        return ["every measured amplitude is zero: at a non-zero voltage the model responds unless "
                "the patches do not excite the mode at all; check the amplitude column and its unit"]
    return []


def _verdict_warnings(params, gof) -> list[str]:
    out = []
    if gof.consistent is False:
        out.append(f"goodness of fit: {gof.message}; no parameter is called identified")
    for e in params.values():
        if e.determined and not e.identifiable and gof.consistent is not False:
            out.append(f"{e.name} = {e.value:.4g} {e.unit} is not identified: {e.verdict}")
    return out


def _verdict_suggestions(params, gof) -> list[str]:
    out = []
    if gof.consistent is False:
        out.append("the model does not describe these data: check the units of the columns, the "
                   "measurement point, the mode of each curve, the convention, and whether the "
                   "damping or the frequency calibration must be fitted too")
    wide = [e.name for e in params.values()
            if e.determined and not e.identifiable and e.interval is not None and gof.consistent is not False]
    if wide:
        out.append(f"to narrow the interval of {', '.join(wide)}: more points, larger voltages (the "
                   "non-linear terms grow with the amplitude), curves at further frequencies near the "
                   "resonance or a backbone, or less noise")
    return out


def _combinations(data, space, rows, labels, sigma2) -> tuple:
    """Right singular vectors as weights per change of each parameter that moves the residuals by
    one (scale_j / |J_j|); the determined ones with standard error sigma / s_i in those units.
    """
    out = []
    norms = data.column_norms
    unit = np.where(norms > 0, space.scale / np.where(norms > 0, norms, 1.0), np.inf)
    inverse = np.where(norms > 0, data.column_scale, 1.0)
    for i, v in enumerate(data.vectors):
        determined = i < data.rank
        s = float(data.singular_values[i])
        direction = inverse * v
        direction /= np.linalg.norm(direction)
        text, _ = describe(v, space.names, unit)
        _, acts = describe(direction, space.names, space.scale, rows, labels)
        err = float(np.sqrt(sigma2) / s) if determined and s > 0 else None
        out.append(Combination(dict(zip(space.names, map(float, v))), s, determined, err, text, acts))
    return tuple(out)


def _derived(problem, space, x, data, cov) -> dict:
    """gamma2 and the damping ratio of each mode; standard error sqrt(grad^T cov grad) where the
    gradient has no null-space component, else None.
    """
    funcs: dict[str, tuple[str, Callable]] = {}
    if any(n in space.names for n in ("youngs_modulus_1", "youngs_modulus_2", "d31_1", "d31_2")):
        funcs["gamma2"] = ("Pa m/V", lambda v: space.fitted_material(v).gamma2)
    if any(n in space.names for n in ("alpha", "beta", FREQUENCY_SCALE)):
        for k in problem.templates.modes:
            funcs[f"damping_ratio_{k + 1}"] = ("", lambda v, k=k: _zeta(problem, space, v, k))
    out = {}
    inverse = np.where(data.column_norms > 0, data.column_scale, 1.0)
    for name, (unit, q) in funcs.items():
        value = float(q(space.values(x)))
        grad = central_jacobian(lambda xx, q=q: np.atleast_1d(q(space.values(xx))), x, step=1e-6)[0]
        scaled = grad * inverse
        size = np.linalg.norm(scaled)
        null = data.null_space
        ok = size == 0 or (np.linalg.norm(null @ scaled) / size < 1e-3 if null.size else True)
        err = float(np.sqrt(max(grad @ cov @ grad, 0.0))) if ok else None
        out[name] = (value, err, unit)
    return out


def _zeta(problem, space, values, k) -> float:
    co = problem.coefficient_values(*space.model_inputs(values))  # unvalidated: gradient steps
    i = problem.templates.modes.index(k)
    return co["d"][i] / (2.0 * np.sqrt(co["m"][i] * co["c"][i]))


def _alternatives(space, x, cost, others, sigma2) -> list[dict]:
    """Other starts' solutions that fit as well (2 delta cost < sigma^2) but lie elsewhere."""
    found: list[np.ndarray] = []
    out = []
    for xo, c in others:
        if not np.isfinite(c) or 2 * (c - cost) > sigma2 + 1e-10 * cost + 1e-30:
            continue
        if np.linalg.norm(xo - x) <= 1e-3 * max(1.0, float(np.linalg.norm(x))):
            continue
        if any(np.linalg.norm(xo - f) <= 1e-3 * max(1.0, float(np.linalg.norm(f))) for f in found):
            continue
        found.append(xo)
        values = space.values(xo)
        mat = space.fitted_material(values)
        out.append({n: float(getattr(mat, n)) if hasattr(mat, n) else float(values[n])
                    for n in space.names})
    return out


def _alternative_warnings(alternatives, problem) -> tuple:
    if not alternatives:
        return ()
    text = "; ".join(", ".join(f"{n} = {v:.4g}" for n, v in a.items()) for a in alternatives)
    hint = ""
    if all(c.kind == "amplitude" for c in problem.curves):
        hint = (" (at the linear natural frequency eps1 enters the balance squared, so its sign, "
                "and with it the sign of E_c^(2), is seen only through the detuning; add a curve "
                "off resonance, a sweep or a backbone)")
    return (f"{len(alternatives)} other solution(s) fit the data equally well (within the noise): "
            f"{text}{hint}",)


def _warnings(params, bad, predictions, best, correlation, space) -> list[str]:
    out = []
    for n in bad:
        e = params[n]
        if e.fitted:
            out.append(f"{n} is not determined individually by these data; its value "
                       f"{e.value:.4g} {e.unit} only represents a combination the data fix "
                       "(see combinations), so no standard error is given")
        else:
            out.append(f"{n} is not identifiable from these data: held at its start value "
                       f"{e.start:.4g} {e.unit}, no standard error")
    missing = sum(int(np.sum(~np.isfinite(p))) for p in predictions)
    if missing:
        out.append(f"the model has no steady state for {missing} measured point(s) "
                   "(penalised residuals)")
    if not best.success:
        out.append(f"least squares did not converge: {best.message}")
    for a, b in zip(*np.triu_indices(len(space.names), 1)):
        if abs(correlation[a, b]) > 0.99:  # NaN (not determined) never is
            out.append(f"{space.names[a]} and {space.names[b]} are strongly correlated "
                       f"(correlation {correlation[a, b]:+.4f}): the data fix mainly a combination")
    return out


def calibration(problem: Problem, cal_mode, s_fit, stderr_s, calibrated) -> Calibration | None:
    """The Calibration record, or None when the frequency was not calibrated."""
    if not calibrated and problem.frequency_scale == 1.0:
        return None
    f0 = problem.natural_frequency(cal_mode) / problem.frequency_scale / (2 * np.pi)
    total = problem.frequency_scale * s_fit
    err = None if stderr_s is None else stderr_s * problem.frequency_scale * f0
    return Calibration(cal_mode + 1, f0, f0 * total, total, bool(calibrated), err)
