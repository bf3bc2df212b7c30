"""Backbones: the free, undamped periodic motions of a mode (a nonlinear normal mode)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from ..errors import PiezobeamError
from ._assemble import assemble
from .balance import Balance
from .continuation import trace
from .harmonics import with_harmonics
from .problems import FreeProblem
from .response import _number, _settings

if TYPE_CHECKING:
    from .continuation import Settings
    from .model import SteadyModel
    from .result import SteadyPath

__all__ = ["backbone", "linear_mode"]

_START_FRACTION = 1e-3


def linear_mode(model, mode):
    """(omega_k in rad/s, mass-normalised shape phi_k) of K phi = omega^2 M phi, k = ``mode`` (0-based).

    The sign of phi_k makes ``output @ phi_k >= 0``.
    """
    if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or not 0 <= mode < model.n:
        raise PiezobeamError(f"mode: expected a 0-based mode index from 0 to {model.n - 1}, got {mode!r}")
    M, K = model.mass, model.stiffness
    if sp.issparse(M) or sp.issparse(K):
        from scipy.sparse.linalg import eigsh
        values, vectors = eigsh(sp.csc_matrix(K), k=mode + 1, M=sp.csc_matrix(M), sigma=0.0)
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
    else:
        values, vectors = scipy.linalg.eigh(np.asarray(K, float), np.asarray(M, float))
    if values[mode] <= 0:
        raise PiezobeamError(f"mode: mode {mode} has no positive linear frequency (omega^2 = {values[mode]:g})")
    phi = vectors[:, mode]
    phi = phi / math.sqrt(phi @ (M @ phi))
    if np.asarray(model.output, float) @ phi < 0:
        phi = -phi                           # the output sees the mode with a positive sign
    return math.sqrt(values[mode]), phi


def backbone(model: SteadyModel, *, mode: int, harmonics: int | str = 5, amplitude_max: float,
             share_tolerance: float = 1e-3, max_harmonics: int = 25, step: float | None = None,
             max_steps: int | None = None, tolerance: float | None = None,
             settings: Settings | None = None) -> SteadyPath:
    """The backbone of mode ``mode``: free undamped periodic motions (D = 0, U = 0), continued in amplitude.

    The frequency is an unknown; a phase condition fixes the time origin (the mode's harmonic-1
    velocity vanishes at t = 0) and an unfolding term xi M q', zero on the solutions, makes the
    conservative problem regular.  The path starts on the linear mode at 1e-3 ``amplitude_max``.

    Parameters
    ----------
    model : SteadyModel
        Its damping and excitation are ignored.
    mode : int
        0-based index of the linear mode (ascending frequency).
    harmonics : int or "auto", default 5
    amplitude_max : float
        Harmonic-1 amplitude at the output where the path ends, m.
    share_tolerance, max_harmonics, step, max_steps, tolerance, settings
        As for :func:`~piezobeam.mhb.frequency_response`.

    Returns
    -------
    SteadyPath
        ``parameter == "amplitude"``; ``frequency_hz`` is the free-vibration frequency;
        ``stability_computed`` is False (conservative motions are at best neutrally stable).

    Examples
    --------
    The hardening Duffing oscillator q'' + q + 0.1 q^3 = 0 at harmonic-1 amplitude 1 (the
    first-order backbone omega^2 = 1 + 3/4 0.1 A^2 gives 1.0368):

    >>> from piezobeam.mhb import PolynomialModel, backbone
    >>> duffing = PolynomialModel([[1.0]], [[0.0]], [[1.0]], [(0, 0.1, [3])])
    >>> bb = backbone(duffing, mode=0, harmonics=5, amplitude_max=1.0)
    >>> round(float(bb.frequency_hz[-1] * 2 * 3.141592653589793), 4)
    1.0369
    """
    a_max = _number("amplitude_max", amplitude_max, positive=True)
    omega0, phi = linear_mode(model, mode)
    seen = float(np.asarray(model.output, float) @ phi)
    if abs(seen) <= 1e-12 * np.abs(model.output).max(initial=0.0) * np.abs(phi).max():
        raise PiezobeamError(f"mode: the output does not see mode {mode} (output @ shape = 0)")
    settings = _settings(settings, step, max_steps, tolerance)
    a0 = _START_FRACTION * a_max

    def run(H):
        b = Balance(model, H)
        problem = FreeProblem(b, shape=phi, omega0=omega0, bounds=(0.0, a_max), x_scale=a_max / abs(seen))
        y0 = np.zeros(b.size + 2)
        y0[b.n: 2 * b.n] = a0 / seen * phi
        y0[-2] = omega0
        tr = trace(problem, y0, start_value=a0, direction=+1, settings=settings)
        return assemble(problem, tr, parameter="amplitude", observer=None, settings=settings,
                        share_tolerance=share_tolerance, stability=False)

    return with_harmonics(run, harmonics, max_harmonics)
