"""Stable steady states of a continued path at chosen frequencies, solved on the balance.

A continued frequency response (:class:`~piezobeam.mhb.SteadyPath`) is cut at its located
bifurcations (folds, and any other loss of stability) into pieces on which the frequency is
monotone; the stable pieces are the *branches* a measurement or a slow sweep can be on.  A
branch ends at a located bifurcation (a state on the balance, found by the continuation), at
the band's end, or, where the continuation could not locate a fold, at the last path point
before the frequency turns.

At a frequency inside a branch the state is Newton-corrected on the balance from the chord
between the two branch points around it; it is accepted when it is stable and lies on that
stretch of the branch, otherwise the stretch is halved first (its midpoint corrected onto the
path on the hyperplane orthogonal to the chord).  The state found is the balance's solution at
that frequency on that branch: a smooth function of the model's parameters, whatever points the
continuation happened to place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..mhb.balance import Balance
from ..mhb.continuation import Counters, Settings, correct
from ..mhb.hill import GROWTH_TOLERANCE
from ..mhb.problems import FrequencyProblem
from ..mhb.response import refine_state

__all__ = ["Branch", "BranchSet", "output_amplitude"]

_MAX_HALVINGS = 30


def output_amplitude(balance: Balance, x) -> float:
    """Harmonic 1 at the model's output of the balance state ``x``, m."""
    c = balance.output_coefficients(x)
    return float(math.hypot(c[1], c[2]))


class _Node(NamedTuple):
    omega: float
    x: np.ndarray
    amplitude: float
    stable: bool
    boundary: bool
    position: int


@dataclass(frozen=True, eq=False)
class Branch:
    """A stable piece of a path, in increasing frequency.

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Excitation frequencies of its points (path points and end bifurcations), rad/s.
    states : ndarray, shape (k, size)
        Their balance unknowns.
    amplitude_m : ndarray, shape (k,)
        Harmonic 1 at the output, m.
    first : int
        Path index of its first point in continuation order (to tell the branches apart).
    """

    omega: np.ndarray
    states: np.ndarray
    amplitude_m: np.ndarray
    first: int

    def covers(self, omega: float) -> bool:
        return bool(self.omega[0] <= omega <= self.omega[-1])

    def nearest_end(self, omega: float) -> int:
        """Index (0 or -1) of the end nearer to ``omega``."""
        return 0 if abs(omega - self.omega[0]) <= abs(omega - self.omega[-1]) else -1


class BranchSet:
    """The stable branches of one frequency response, and their states at any frequency.

    Parameters
    ----------
    path : SteadyPath
        A frequency response with stability (``stability_computed``) of ``model``.
    model : SteadyModel
        The model the path belongs to.
    """

    def __init__(self, path, model):
        self.path = path
        self.voltage = float(path.voltage_v[0])
        self.balance = Balance(model, path.harmonics)
        w = 2 * math.pi * path.frequency_hz
        size = self.balance.size
        x0 = path.coefficients.reshape(len(w), size)
        self.problem = FrequencyProblem(self.balance, voltage=self.voltage, bounds=(w.min(), w.max()),
                                        x_scale=float(np.max(np.linalg.norm(x0, axis=1))),
                                        parameter_scale=float(np.ptp(w)) or float(w[0]))
        self.counters = Counters()
        self.branches = tuple(self._split(path, w, x0))

    # -- cutting the path -------------------------------------------------------------------
    @staticmethod
    def _nodes(path, w, x0):
        """Path points and located bifurcations (boundaries), in path order."""
        extra: dict[int, list] = {}
        for b in path.bifurcations:
            if b.located:
                extra.setdefault(b.index, []).append(b)
        nodes = []
        for i in range(len(w)):
            nodes.append(_Node(w[i], x0[i], float(path.amplitude_m[i]), bool(path.stable[i]), False, i))
            for b in sorted(extra.get(i, []), key=lambda b: abs(2 * math.pi * b.frequency_hz - w[i])):
                nodes.append(_Node(2 * math.pi * b.frequency_hz, np.ravel(b.coefficients), b.amplitude_m,
                                   True, True, i))
        return nodes

    def _split(self, path, w, x0):
        """The stable pieces between boundaries, unstable points and turns of the frequency."""
        pieces: list[list[_Node]] = []
        current: list[_Node] = []
        for node in self._nodes(path, w, x0):
            if node.boundary:
                pieces.append([*current, node])
                current = [node]
            elif not node.stable:
                pieces.append(current)
                current = []
            else:
                if len(current) >= 2 and (node.omega - current[-1].omega) * (current[-1].omega - current[-2].omega) < 0:
                    pieces.append(current)       # the frequency turned without a located fold
                    current = [current[-1]]
                current.append(node)
        pieces.append(current)
        for piece in pieces:
            if len(piece) < 2 or all(n.boundary for n in piece):
                continue
            piece = sorted(piece, key=lambda n: n.omega)
            yield Branch(omega=np.array([n.omega for n in piece]), states=np.array([n.x for n in piece]),
                         amplitude_m=np.array([n.amplitude for n in piece]), first=min(n.position for n in piece))

    # -- states at a frequency -----------------------------------------------------------------
    def amplitude(self, x) -> float:
        """Harmonic 1 of the output of state ``x``, m."""
        return output_amplitude(self.balance, x)

    def state(self, branch: Branch, omega: float):
        """The state (x) of ``branch`` at ``omega`` (rad/s) on the balance, or None (not covered or not found)."""
        if not branch.covers(omega):
            return None
        j = int(np.clip(np.searchsorted(branch.omega, omega) - 1, 0, len(branch.omega) - 2))
        return self._solve(branch.states[j], branch.omega[j], branch.states[j + 1], branch.omega[j + 1], omega)

    def _solve(self, xa, wa, xb, wb, omega):
        for _ in range(_MAX_HALVINGS):
            t = 0.0 if wb == wa else (omega - wa) / (wb - wa)
            guess = xa + t * (xb - xa)
            got = refine_state(self.balance, guess, omega=omega, voltage=self.voltage, stability=True,
                               tolerance=1e-12, max_iterations=30)
            if got is not None and self._accept(got, guess, xa, xb, omega):
                return got[0]
            mid = self._midpoint(xa, wa, xb, wb)
            if mid is None:
                return None
            xm, wm = mid
            if (wm - wa) * (omega - wm) >= 0:       # omega between wm and wb
                xa, wa = xm, wm
            else:
                xb, wb = xm, wm
        return None

    @staticmethod
    def _accept(got, guess, xa, xb, omega):
        x, exponents = got
        stable = exponents is not None and not np.any(exponents.real > GROWTH_TOLERANCE * omega)
        return stable and float(np.linalg.norm(x - guess)) <= float(np.linalg.norm(xb - xa))

    def _midpoint(self, xa, wa, xb, wb):
        """The path point halfway between two of its points (corrected orthogonally to the chord)."""
        ya, yb = np.append(xa, wa), np.append(xb, wb)
        s = self.problem.scale(ya)
        row = (yb - ya) / s**2
        guess = 0.5 * (ya + yb)
        got = correct(self.problem, guess, row, float(row @ guess), s, Settings(), self.counters)
        if got is None:
            return None
        y = got[0]
        return y[:-1], float(y[-1])
