"""Synthetic measurements from a system: what an experiment would record, with noise.

As the paper's experiment (section 5): the voltage (for a sweep the frequency) is stepped
up and the response followed, so each point records the stable steady state nearest the
previous one; a backbone records the reachable peak at each voltage and its frequency.
Noise is relative, A (1 + noise N(0, 1)) clipped at zero, 0 <= noise < 1.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .._frequency import keyword_arguments
from ..errors import PiezobeamError
from ..system import PiezoBeam
from .data import Curve
from .kinds import CURVE_KINDS, curve_kind
from .problem import Problem
from .validate import model_coefficients

__all__ = ["synthesize"]


@keyword_arguments(2)
def synthesize(system: PiezoBeam, voltages, *, frequency_hz=None, point=None, noise: float = 0.01,
               seed=None, kind: str = "amplitude", mode: int | None = None, material=None,
               modal=None, solver=None, label: str = "") -> Curve:
    """Synthetic measured curve of ``system``.

    Parameters
    ----------
    system : PiezoBeam
    voltages : array_like, shape (n,) or float
        U0, V (a float for a sweep).
    frequency_hz : array_like or float, optional
        Excitation frequency (an array for a sweep); default the natural frequency of ``mode``;
        for a backbone it only chooses the mode.
    point : float, optional
        Measurement point x, m; default ``system.default_point``.
    noise, seed : float, int
        Relative standard deviation of the amplitude noise, 0 <= noise < 1; its seed.
    kind : {'amplitude', 'backbone', 'sweep'}
    mode : int, optional
        1-based; default the mode nearest ``frequency_hz``, else 1.
    label : str, optional
        Default kind, mode and what is fixed, e.g. ``amplitude-mode1-15.58Hz``, ``sweep-mode1-20V``.

    Returns
    -------
    Curve
        With ``mode`` and ``label`` recorded.

    Raises
    ------
    PiezobeamError
        For bad input (kind, noise, point, voltages, frequencies, mode, a label a measurement
        file cannot hold) and where the model has no bounded steady state (or, for a backbone,
        no peak) at some point, naming the points, never a curve with NaN amplitudes.

    Examples
    --------
    >>> import numpy as np
    >>> from piezobeam.system import default_system
    >>> curve = synthesize(default_system(), np.linspace(5, 100, 20), frequency_hz=15.58, seed=1)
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
    label = _checked_label(label)
    mode = _checked_mode(mode)
    rng = _rng(seed)
    x = system.check_point(system.default_point if point is None else point, "point")
    if np.ndim(x) != 0:
        raise PiezobeamError(f"point: expected one position, got {np.size(x)}")
    _check_finite(voltages, "voltages", "V")
    if frequency_hz is not None:
        _check_finite(frequency_hz, "frequency_hz", "Hz")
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
    _check_bounded(spec, co, setup.mode + 1, U, f, A)
    A = A * setup.shape
    measured = np.maximum(A * (1.0 + noise * rng.standard_normal(A.size)), 0.0)
    curve = Curve(spec.name, U, f, measured, np.full(U.size, x), mode=setup.mode + 1)
    return replace(curve, label=label or spec.label(curve))


def _checked_label(label) -> str:
    """The label, refused if a measurement file could not hold it (a comment line, or several)."""
    if not isinstance(label, str):
        raise PiezobeamError(f"label: expected text, got {label!r}")
    if label.lstrip().startswith("#"):
        raise PiezobeamError(f"label: {label!r} begins with '#', which starts a comment line in a "
                             "measurement file (the rows would be read as comments)")
    if "\n" in label or "\r" in label:
        raise PiezobeamError(f"label: {label!r} spans several lines; a measurement file holds one row per line")
    return label


def _checked_mode(mode):
    if mode is None:
        return None
    if isinstance(mode, (bool, np.bool_)) or not isinstance(mode, (int, np.integer)) or mode < 1:
        raise PiezobeamError(f"mode: expected a positive integer (1 = first), got {mode!r}")
    return int(mode)


def _rng(seed):
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError) as err:
        raise PiezobeamError(f"seed: {err}") from None


def _check_finite(values, name: str, unit: str) -> None:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name}: expected numbers in {unit}, got {values!r}") from None
    if a.size == 0:
        raise PiezobeamError(f"{name}: no values given")
    bad = a[~np.isfinite(a)]
    if bad.size:
        raise PiezobeamError(f"{name}: every value must be finite, got {bad[0]!r} {unit}")


def _check_bounded(spec, co, mode: int, U, f, A) -> None:
    """Refuse a curve with points the model has no bounded steady state (or peak) for."""
    missing = ~np.isfinite(A)
    if not missing.any():
        return
    if spec.name == "backbone":
        zeta = co.d / (2.0 * np.sqrt(co.m * co.c))
        if zeta >= 1 / np.sqrt(2):
            raise PiezobeamError(f"mode {mode}: damping ratio {zeta:.3g} >= 1/sqrt(2), so its response has "
                                 "no resonance peak and there is no backbone; choose a lower mode")
    where = ", ".join(f"{u:g} V at {fk:.6g} Hz" for u, fk in list(zip(U[missing], f[missing]))[:3])
    more = f" and {int(missing.sum()) - 3} more" if missing.sum() > 3 else ""
    what = "resonance peak" if spec.name == "backbone" else "bounded steady state"
    raise PiezobeamError(f"{spec.name} curve of mode {mode}: the model has no {what} at {int(missing.sum())} "
                         f"of {U.size} points ({where}{more}); choose a smaller voltage range or another "
                         "frequency")
