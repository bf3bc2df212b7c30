"""What a slow sweep reports as data: its jump frequencies and its resonance peak.

:class:`SweepObservation` holds the scalars of a measured sweep at one voltage with their
standard errors; :func:`sweep_features` predicts them by the engine's continuation
(:func:`piezobeam.mhb.frequency_response`, folds located).  The sweep up follows the path's
stable points from the low end of the band while the frequency rises; where it stops (a
fold, or a loss of stability) it jumps: the jump up frequency; the sweep down likewise from
the high end (NaN: no jump in the band).  The peak is the largest fundamental amplitude the
two stable runs pass, maximised on the balance between path points (:func:`_top`); the top
of an unstable part is no peak (a slow sweep does not reach it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import PiezobeamError

__all__ = ["SweepObservation", "sweep_features", "FEATURES"]

#: Scalar of a sweep -> its unit.
FEATURES = {"jump_up_hz": "Hz", "jump_down_hz": "Hz", "peak_hz": "Hz", "peak_m": "m"}


@dataclass(frozen=True)
class SweepObservation:
    """The scalars of one measured sweep at ``voltage`` (V) over ``band_hz`` at ``point`` (m):
    ``jump_up_hz``, ``jump_down_hz``, ``peak_hz``, ``peak_m`` as (value, standard error), Hz
    or m (the fundamental of w at the peak), or None where not measured.
    """

    voltage: float
    band_hz: tuple
    point: float
    jump_up_hz: tuple | None = None
    jump_down_hz: tuple | None = None
    peak_hz: tuple | None = None
    peak_m: tuple | None = None

    def __post_init__(self):
        lo, hi = (float(v) for v in self.band_hz)
        if not 0 < lo < hi:
            raise PiezobeamError(f"sweep: band_hz: expected 0 < lowest < highest, got {self.band_hz!r}")
        object.__setattr__(self, "band_hz", (lo, hi))
        for name in FEATURES:
            pair = getattr(self, name)
            if pair is None:
                continue
            value, se = (float(v) for v in pair)
            if not (np.isfinite(value) and np.isfinite(se) and se > 0):
                raise PiezobeamError(f"sweep: {name}: expected [value, standard error > 0], got {pair!r}")
            object.__setattr__(self, name, (value, se))
        if not self.measured:
            raise PiezobeamError(f"sweep at {self.voltage:g} V: nothing measured; give some of {', '.join(FEATURES)}")

    @property
    def measured(self) -> tuple:
        """Names of the scalars given."""
        return tuple(n for n in FEATURES if getattr(self, n) is not None)

    def residuals(self, features: dict, penalty: float) -> np.ndarray:
        """(model - data) / se of every scalar given; ``penalty`` where the model has none."""
        out = []
        for n in self.measured:
            value, se = getattr(self, n)
            r = (features[n] - value) / se
            out.append(r if np.isfinite(r) else penalty)
        return np.asarray(out, float)


def sweep_features(model, *, voltage: float, band_hz, harmonics: int = 3) -> dict:
    """``jump_up_hz``, ``jump_down_hz``, ``peak_hz``, ``peak_m`` of slow sweeps of ``model`` (its
    ``output`` at the measurement point) at U0 = ``voltage`` over ``band_hz`` (module
    docstring); NaN where there is none (no jump, or the continuation did not cross the band).
    """
    from ..mhb import frequency_response

    path = frequency_response(model, voltage=float(voltage), band_hz=band_hz, harmonics=harmonics,
                              stability=True, bifurcations=True)
    out = dict.fromkeys(FEATURES, np.nan)
    f, a, ok = (np.asarray(v) for v in (path.frequency_hz, path.amplitude_m, path.stable))
    if not path.success or f.size < 3:
        return out
    folds = [b for b in path.bifurcations if b.kind == "fold"]
    n = f.size
    up = 0
    while up + 1 < n and ok[up + 1] and f[up + 1] > f[up]:
        up += 1
    down = n - 1
    while down - 1 >= 0 and ok[down - 1] and f[down - 1] < f[down]:
        down -= 1
    points = []
    for end, key, side in ((up, "jump_up_hz", 1), (down, "jump_down_hz", -1)):
        if (side == 1 and end == n - 1) or (side == -1 and end == 0):
            continue  # the sweep crossed the band without a jump
        fold = _fold_near(folds, end, end + side)
        out[key] = fold.frequency_hz if fold is not None else f[end]
        if fold is not None:
            points.append((fold.amplitude_m, fold.frequency_hz))
    for lo, hi in ((0, up), (down, n - 1)):
        i = lo + int(np.argmax(a[lo:hi + 1]))
        points.append(_top(model, path, i, voltage, harmonics, lo, hi) if hi > lo else (a[i], f[i]))
    out["peak_m"], out["peak_hz"] = (float(v) for v in max(points))
    return out


def _fold_near(folds, *indices):
    """The located fold at or between the path points ``indices`` (within one point), or None."""
    near = [b for b in folds if min(indices) - 1 <= b.index <= max(indices) + 1]
    return min(near, key=lambda b: min(abs(b.index - i) for i in indices)) if near else None


def _top(model, path, i, voltage, harmonics, lo, hi):
    """(amplitude, frequency) of the largest fundamental on the path segments next to point i
    within the run lo..hi: the amplitude of the balance's state maximised over the frequency
    (bounded Brent), each state found by Newton from the coefficients interpolated along the
    segment.  The top may lie between a fold and the next point, so the ends of a run count."""
    from scipy.optimize import minimize_scalar

    from ..mhb.balance import Balance
    from ..mhb.output import harmonic_phasors
    from ..mhb.response import refine_state

    f, a = np.asarray(path.frequency_hz), np.asarray(path.amplitude_m)
    x = np.asarray(path.coefficients).reshape(f.size, -1)
    balance = Balance(model, harmonics)
    best = (float(a[i]), float(f[i]))
    for j in (i - 1, i + 1):
        if not lo <= j <= hi or f[j] == f[i]:
            continue

        def amplitude(hz, j=j):
            t = (hz - f[i]) / (f[j] - f[i])
            found = refine_state(balance, (1 - t) * x[i] + t * x[j], omega=2 * np.pi * hz, voltage=voltage)
            if found is None:
                return np.nan
            return float(abs(harmonic_phasors(balance.output_coefficients(found[0]))[1]))

        a_lo, a_hi = sorted((float(f[i]), float(f[j])))
        res = minimize_scalar(lambda hz: -amplitude(hz), bounds=(a_lo, a_hi), method="bounded",
                              options={"xatol": 1e-10 * a_hi})
        if np.isfinite(res.fun) and -res.fun > best[0]:
            best = (-float(res.fun), float(res.x))
    return best
