"""Identification of the non-linear material parameters from measurements (section 5).

- :func:`read_measurements`, :func:`read_csv`, :func:`write_csv`, :class:`Curve` -- data files
- :func:`synthesize` -- synthetic measurements from a system
- :func:`fit` -> :class:`FitResult` -- least squares with statistics and identifiability;
  :func:`explain` -- the result in words
- :func:`validate`, :func:`predict` -- a system's prediction of another measured curve
- :func:`profile_intervals` -- profile-likelihood intervals; :func:`sample_posterior` -- emcee
- :func:`design_experiment` -> :class:`DesignResult` -- which experiment determines which parameter
- :func:`fit_experiments` -> :class:`JointFitResult` -- several :class:`Experiment` s (harmonics
  tables, sweep scalars) of one material, jointly; :func:`read_manifest`, :func:`read_harmonics`

docs/identification.md describes the file format, the fit and the identifiability analysis.
"""

from .data import KINDS, Curve, parse_csv, read_csv, read_measurements, write_csv
from .design import Candidate, DesignResult, design_experiment
from .experiments import Experiment
from .explain import explain
from .fit import LOSSES, fit
from .joint import JointFitResult, fit_experiments
from .manifest import read_manifest
from .observations import HarmonicData, read_harmonics
from .parameters import PARAMETERS
from .posterior import Posterior, sample_posterior
from .problem import RESIDUALS
from .profile import ProfileResult, profile_intervals
from .result import Calibration, Combination, Estimate, FitResult
from .sweeps import SweepObservation
from .synth import synthesize
from .validate import Validation, predict, validate

__all__ = [
    "Curve", "KINDS", "read_csv", "read_measurements", "parse_csv", "write_csv",
    "synthesize", "fit", "explain", "FitResult", "Estimate", "Combination", "Calibration",
    "validate", "predict", "Validation", "PARAMETERS", "LOSSES", "RESIDUALS",
    "design_experiment", "DesignResult", "Candidate", "profile_intervals", "ProfileResult",
    "sample_posterior", "Posterior",
    "Experiment", "fit_experiments", "JointFitResult", "read_manifest", "read_harmonics", "HarmonicData",
    "SweepObservation",
]
