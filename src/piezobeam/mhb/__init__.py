"""The steady-state engine: multi-harmonic balance with continuation, stability and bifurcations.

Generic in the model (:class:`SteadyModel`: M q'' + D q' + K q + force(q, u[, q', q'']) = 0,
u = U cos(Omega t)); it knows nothing about piezoceramics.

- :class:`SteadyModel` -- the protocol; :class:`PolynomialModel` -- monomial terms;
  :func:`oscillator_model` -- the single-mode equation (26) incl. q and h
- :func:`frequency_response`, :func:`voltage_response` -- forced paths with Hill stability and bifurcations
- :func:`jump_destinations` -- where a slow sweep lands after each fold (by time integration)
- :func:`refine_state` -- Newton on the balance at fixed (Omega, U), e.g. between path points
- :func:`backbone` -- free undamped periodic motions of a mode (nonlinear normal mode)
- :class:`SteadyPath`, :class:`Bifurcation`, :class:`Ending` -- the results (``SteadyPath.status``
  is the project's :class:`piezobeam.results.Status`; ``ending`` says how the continuation ended)
- :class:`Balance` -- the AFT residual and exact Jacobian (for custom solvers)
- :func:`simulate`, :func:`periodic_orbit`, :func:`monodromy`, :func:`orbit_start` -- time
  integration of any model (the independent check: harmonics, Floquet multipliers)
"""

from .backbone import backbone
from .balance import Balance
from .jumps import Jump, jump_destinations
from .model import PolynomialModel, SteadyModel, oscillator_model
from .response import frequency_response, refine_state, voltage_response
from .result import Bifurcation, Ending, SteadyPath
from .simulate import Simulation, monodromy, orbit_start, periodic_orbit, simulate

__all__ = ["SteadyModel", "PolynomialModel", "oscillator_model", "Balance",
           "frequency_response", "voltage_response", "refine_state", "backbone",
           "SteadyPath", "Bifurcation", "Ending", "simulate", "Simulation", "monodromy", "periodic_orbit",
           "orbit_start", "jump_destinations", "Jump"]


def __getattr__(name: str):
    if name == "Status":
        import warnings

        warnings.warn("piezobeam.mhb.Status is now piezobeam.mhb.Ending (SteadyPath.ending); "
                      "SteadyPath.status is piezobeam.results.Status", DeprecationWarning, stacklevel=2)
        return Ending
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
