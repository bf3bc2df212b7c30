"""Synthetic measurements from a system: what an experiment would record, with noise.

The experiment is mimicked as the paper describes it (section 5): the voltage (or, for a
sweep, the frequency) is increased step by step and the response followed, so at each
point the stable steady state nearest the previous one is recorded.  A backbone records the
peak of the frequency response at each voltage and the frequency of the peak.  Noise is
relative: A (1 + noise N(0, 1)), clipped at zero, with 0 <= noise < 1 (a relative standard
deviation of 1 or more would clip a sixth or more of the samples and bias the curve; real
vibrometer data are at the percent level).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import PiezobeamError
from ..system import PiezoBeam
from .data import Curve
from .kinds import CURVE_KINDS, curve_kind
from .problem import Problem
from .validate import model_coefficients

__all__ = ["synthesize"]


def synthesize(system: PiezoBeam, voltages, frequency_hz=None, point=None, noise: float = 0.01,
               seed=None, kind: str = "amplitude", mode: int | None = None, *, material=None,
               modal=None, solver=None, label: str = "") -> Curve:
    """Synthetic measured curve of ``system``.

    Parameters
    ----------
    system : PiezoBeam
    voltages : array_like, shape (n,) or float
        U0, V (a float for a sweep).
    frequency_hz : array_like or float, optional
        Excitation frequency (an array for a sweep).  Default: the natural frequency of
        ``mode``.  For a backbone it only chooses the mode.
    point : float, optional
        Measurement point x, m; default ``system.default_point``.
    noise : float
        Relative standard deviation of the amplitude noise, 0 <= noise < 1.
    seed : int, optional
    kind : {'amplitude', 'backbone', 'sweep'}
    mode : int, optional
        1-based mode; default the mode nearest ``frequency_hz``, else 1.
    label : str, optional
        Default: kind, mode and what is held fixed, e.g. ``amplitude-mode1-15.58Hz``,
        ``sweep-mode1-20V``, ``backbone-mode2`` (:meth:`CurveKind.label
        <piezobeam.identify.kinds.CurveKind.label>`).

    Returns
    -------
    Curve
        With ``mode`` and ``label`` recorded.

    Raises
    ------
    PiezobeamError
        For an unknown kind, noise outside 0 <= noise < 1, a point off the beam, negative
        voltages or non-positive frequencies.

    Examples
    --------
    >>> import numpy as np
    >>> from piezobeam.system import default_system
    >>> curve = synthesize(default_system(), np.linspace(5, 100, 20), 15.58, seed=1)
    >>> curve.kind, curve.mode, len(curve), curve.label
    ('amplitude', 1, 20, 'amplitude-mode1-15.58Hz')
    """
    spec = curve_kind(kind)
    if spec is None:
        raise PiezobeamError(f"unknown kind {kind!r}; expected one of {', '.join(CURVE_KINDS)}")
    try:
        noise = float(noise)
    except (TypeError, ValueError):
        raise PiezobeamError(f"noise: expected a number, got {noise!r}") from None
    if not 0 <= noise < 1:
        raise PiezobeamError(f"noise: the relative standard deviation must satisfy 0 <= noise < 1, "
                             f"got {noise:g}")
    x = system.check_point(system.default_point if point is None else point, "point")
    if np.ndim(x) != 0:
        raise PiezobeamError(f"point: expected one position, got {np.size(x)}")
    U, f = spec.synthetic_points(voltages, frequency_hz)
    probe_f = f if frequency_hz is not None else np.ones_like(U)
    probe = Curve(spec.name, U, probe_f, np.zeros(U.size), np.full(U.size, x),
                  mode=mode if mode is not None else (None if frequency_hz is not None else 1))
    problem = Problem.build(system, (probe,), material, modal, solver)
    setup = problem.forward.setups[0]
    co = model_coefficients(problem, system)[setup.mode]
    if frequency_hz is None:
        f = np.full(U.size, co.natural_frequency / (2 * np.pi))
    A, f = spec.record(co, U, f, problem.forward.solver)
    A = A * setup.shape
    rng = np.random.default_rng(seed)
    measured = np.maximum(A * (1.0 + noise * rng.standard_normal(A.size)), 0.0)
    curve = Curve(spec.name, U, f, measured, np.full(U.size, x), mode=setup.mode + 1)
    return replace(curve, label=label or spec.label(curve))
