"""Bayesian posterior of the fitted parameters by affine-invariant ensemble sampling (emcee,
the optional extra ``bayes``): normal residuals with the fit's noise sigma, log L =
-r^T r / (2 sigma^2), a prior uniform within the fit's bounds in its dimensionless x, the
walkers started in a small ball around the estimate.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import PiezobeamError
from ..results import ResultMixin, Status, new_axes, new_figure
from .parameters import ParameterSpace
from .problem import Problem
from .profile import noise_of

__all__ = ["Posterior", "sample_posterior"]


@dataclass(frozen=True, eq=False)
class Posterior(ResultMixin):
    """Posterior ``samples`` (s, p), SI, burn-in discarded; ``success`` for a mean acceptance
    fraction between 0.1 and 0.9 (else ``status`` NOT_CONVERGED: the chain did not mix);
    ``nfev`` likelihood evaluations.
    """

    names: tuple
    samples: np.ndarray
    acceptance: float
    sigma: float
    nfev: int
    success: bool
    message: str

    def interval(self, name: str, level: float = 0.95) -> tuple[float, float]:
        """Central credible interval of ``name``."""
        col = self.samples[:, self.names.index(name)]
        lo, hi = np.quantile(col, [(1 - level) / 2, (1 + level) / 2])
        return float(lo), float(hi)

    _counters = ("nfev",)

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NOT_CONVERGED)

    def to_dict(self) -> dict:
        return {"names": list(self.names), "count": int(self.samples.shape[0]), "status": self.status.value,
                "mean": {n: float(np.mean(self.samples[:, i])) for i, n in enumerate(self.names)},
                "std": {n: float(np.std(self.samples[:, i])) for i, n in enumerate(self.names)},
                "interval_95": {n: list(self.interval(n)) for n in self.names},
                "acceptance": self.acceptance, "sigma": self.sigma, "nfev": self.nfev,
                "success": self.success, "message": self.message}

    def plot(self, ax=None):
        """The marginal density of every parameter against its relative change from the sample
        median (as :meth:`ProfileResult.plot` draws the profiles); returns the Axes.  A Figure
        given instead draws :meth:`plot_corner` into it (the old meaning, deprecated)."""
        from matplotlib.figure import Figure

        if isinstance(ax, Figure):
            warnings.warn("Posterior.plot(fig) is now Posterior.plot_corner(fig)", DeprecationWarning, stacklevel=2)
            return self.plot_corner(ax)
        ax = new_axes(ax)
        for i, name in enumerate(self.names):
            median = float(np.median(self.samples[:, i]))
            ax.hist((self.samples[:, i] - median) / (abs(median) or 1.0), bins=40, density=True, histtype="step",
                    label=name)
        ax.set_xlabel("relative change from the median")
        ax.set_ylabel("posterior density")
        ax.legend(fontsize=8)
        return ax

    def plot_corner(self, fig=None):
        """Corner plot: histograms on the diagonal, sample pairs below; returns the Figure."""
        if fig is None:
            fig = new_figure((2.2 * len(self.names) + 1, 2.2 * len(self.names) + 1))
        p = len(self.names)
        axes = fig.subplots(p, p, squeeze=False)
        for i in range(p):
            for j in range(p):
                ax = axes[i, j]
                if j > i:
                    ax.set_visible(False)
                elif i == j:
                    ax.hist(self.samples[:, i], bins=30, color="C0")
                else:
                    ax.plot(self.samples[:, j], self.samples[:, i], ".", ms=1, alpha=0.3)
                if i == p - 1:
                    ax.set_xlabel(self.names[j], fontsize=8)
                if j == 0 and i > 0:
                    ax.set_ylabel(self.names[i], fontsize=8)
        return fig


def sample_posterior(result, *, steps: int = 2000, walkers: int | None = None, burn: float = 0.3,
                     seed: int = 0) -> Posterior:
    """Sample the posterior (module docstring) of the fitted parameters of ``result``: a
    :class:`FitResult` with the linear loss and no fitted frequency scale, or a
    :class:`JointFitResult` (residuals in standard errors, sigma = 1; every label, frequency
    scales included); ``steps`` per walker, ``walkers`` (default max(4 p, 8), even), the
    fraction ``burn`` discarded.
    """
    try:
        import emcee
    except ImportError:
        raise PiezobeamError("posterior sampling needs emcee: pip install 'piezobeam[bayes]'") from None
    names, fun, x_hat, (lo, hi), scale, sigma = _likelihood(result)
    count = [0]

    def log_prob(x):
        if np.any(x < lo) or np.any(x > hi):
            return -np.inf
        count[0] += 1
        r = fun(x)
        return -0.5 * float(r @ r) / sigma**2

    p = len(names)
    nw = walkers or max(4 * p, 8)
    nw += nw % 2
    spread = np.array([(result.parameters[n].stderr or 1e-3 * abs(result.parameters[n].value) or 1e-3)
                       for n in names]) / scale
    rng = np.random.default_rng(seed)
    x0 = np.clip(x_hat + 0.1 * spread * rng.standard_normal((nw, p)), lo, hi)
    sampler = emcee.EnsembleSampler(nw, p, log_prob)
    sampler.random_state = np.random.RandomState(seed).get_state()
    sampler.run_mcmc(x0, int(steps), progress=False)
    chain = sampler.get_chain(discard=int(burn * steps), flat=True)
    samples = chain * scale
    samples.setflags(write=False)
    acc = float(np.mean(sampler.acceptance_fraction))
    ok = 0.1 <= acc <= 0.9
    message = "" if ok else f"acceptance fraction {acc:.2f} outside 0.1-0.9: the chain did not mix"
    return Posterior(names, samples, acc, float(sigma), count[0], ok, message)


def _likelihood(result):
    """(names, residuals of x, x at the estimate, x bounds, scale, sigma) of a fit's problem."""
    from .joint import JointFitResult, _JointProblem

    if isinstance(result, JointFitResult):
        i = result.inputs
        joint = _JointProblem(i["experiments"], i["shared"], i["separate"], result.values, i["calibrate_frequency"],
                              {})
        return tuple(joint.labels), joint.residuals, joint.start / joint.scale, (joint.lower, joint.upper), \
            joint.scale, 1.0
    if result.loss != "linear":
        raise PiezobeamError("posterior sampling needs a fit with the linear loss")
    if result.calibration is not None and result.calibration.fitted:
        raise PiezobeamError("posterior sampling of a fitted frequency scale is not supported")
    names = tuple(n for n, e in result.parameters.items() if e.fitted)
    ctx = result.context or {}
    problem = Problem.build(result.system, result.curves, result.material, ctx.get("modal"),
                            residuals=result.residual_kind)
    omega = problem.natural_frequency(min(problem.templates.modes))
    space = ParameterSpace.build(result.system, result.material, names, problem.strain_reference, omega)
    return names, problem.residual_function(space), space.x0, space.x_bounds, space.scale, noise_of(result)
