"""Frequencies passed by keyword, with the unit in the name.

Every public solver takes its model positionally and everything else by keyword; the
excitation frequency is ``omega=`` (rad/s) or ``frequency_hz=`` (Hz), never a bare
positional number that could be read either way.  :func:`keyword_arguments` turns a
positional call into one :class:`~piezobeam.errors.PiezobeamError` saying so, and
:func:`to_omega` / :func:`to_hz` accept exactly one of the two spellings.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np

from .errors import PiezobeamError

__all__ = ["TWO_PI", "keyword_arguments", "to_omega", "to_hz", "band_to_omega", "band_to_hz"]

TWO_PI = 2.0 * math.pi

F = TypeVar("F", bound=Callable[..., Any])


def keyword_arguments(positional: int = 1) -> Callable[[F], F]:
    """Decorator: only the first ``positional`` arguments (the model) may be positional.

    A call with more raises :class:`PiezobeamError` naming the frequency keywords the function
    takes (``omega=`` in rad/s, ``frequency_hz=`` in Hz, ``omega_band=``, ``band_hz=``) and
    the arguments that may stay positional.  A method counts ``self`` among ``positional``.
    The signature is read once, when the function is decorated.
    """

    def decorate(func: F) -> F:
        message = _positional_message(func, positional)

        @functools.wraps(func)
        def checked(*args: Any, **kwargs: Any) -> Any:
            if len(args) > positional:
                raise PiezobeamError(message(len(args)))
            return func(*args, **kwargs)

        return cast(F, checked)

    return decorate


_SPELLINGS = (("omega", "rad/s"), ("frequency_hz", "Hz"), ("omega_band", "rad/s"), ("band_hz", "Hz"))


def _positional_message(func: Callable[..., Any], positional: int) -> Callable[[int], str]:
    names = list(inspect.signature(func).parameters)
    own = 1 if names[:1] == ["self"] else 0
    leading = names[own:positional]
    spelled = " or ".join(f"{k}= ({unit})" for k, unit in _SPELLINGS if k in names) \
        or "omega= (rad/s) or frequency_hz= (Hz)"
    after = f"after {', '.join(leading)} " if leading else ""
    allowed = len(leading)

    def message(given: int) -> str:
        return (f"{func.__qualname__}: pass the frequency as {spelled}; every argument {after}is "
                f"keyword-only (got {given - own} positional arguments where {allowed} "
                f"{'is' if allowed == 1 else 'are'} allowed)")

    return message


def _numbers(value: Any, name: str) -> Any:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PiezobeamError(f"{name}: expected numbers, got {value!r:.60}") from None
    return float(arr) if arr.ndim == 0 else arr


def _one(omega: Any, frequency_hz: Any, names: tuple[str, str], required: bool) -> tuple[str | None, Any]:
    if omega is not None and frequency_hz is not None:
        raise PiezobeamError(f"give {names[0]}= (rad/s) or {names[1]}= (Hz), not both")
    if omega is None and frequency_hz is None:
        if required:
            raise PiezobeamError(f"the excitation frequency is missing: pass {names[0]}= (rad/s) "
                                 f"or {names[1]}= (Hz)")
        return None, None
    return (names[0], omega) if omega is not None else (names[1], frequency_hz)


def to_omega(omega: Any = None, frequency_hz: Any = None, *, required: bool = True) -> Any:
    """Omega in rad/s (float or ndarray) from exactly one of ``omega`` and ``frequency_hz``.

    Examples
    --------
    >>> round(to_omega(frequency_hz=1.0), 6)
    6.283185
    """
    name, value = _one(omega, frequency_hz, ("omega", "frequency_hz"), required)
    if name is None:
        return None
    value = _numbers(value, name)
    return value if name == "omega" else TWO_PI * value


def to_hz(omega: Any = None, frequency_hz: Any = None, *, required: bool = True) -> Any:
    """f in Hz (float or ndarray) from exactly one of ``omega`` and ``frequency_hz``."""
    name, value = _one(omega, frequency_hz, ("omega", "frequency_hz"), required)
    if name is None:
        return None
    value = _numbers(value, name)
    return value if name == "frequency_hz" else value / TWO_PI


def band_to_omega(omega_band: Any = None, band_hz: Any = None) -> Any:
    """A frequency band or grid in rad/s from ``omega_band`` or ``band_hz``."""
    name, value = _one(omega_band, band_hz, ("omega_band", "band_hz"), True)
    value = np.asarray(_numbers(value, cast(str, name)), dtype=float)
    return value if name == "omega_band" else TWO_PI * value


def band_to_hz(omega_band: Any = None, band_hz: Any = None) -> Any:
    """A frequency band in Hz from ``omega_band`` or ``band_hz``."""
    name, value = _one(omega_band, band_hz, ("omega_band", "band_hz"), True)
    value = np.asarray(_numbers(value, cast(str, name)), dtype=float)
    return value if name == "band_hz" else value / TWO_PI
