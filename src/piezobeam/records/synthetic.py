"""Synthetic time records: the Ritz model integrated from rest, transient included, with noise.

:func:`simulated_records` plays a stepped-sine experiment on a reduced model with the
project's time integrator (:func:`piezobeam.integrate.simulate`, compiled RK4): every step
starts from rest, so the start-up transient is in the record, and white noise of a stated
standard deviation is added to the displacement at the point.  ``simulate`` reports the last
period it integrates; a record is assembled from two chains of two-period runs, the second
started from the first states of the first's shown periods, so that the record runs on
without a gap from the second period (a two-period run cannot show the first).
"""

from __future__ import annotations

import numpy as np

from .._frequency import keyword_arguments
from ..errors import PiezobeamError
from .record import Record, Records

__all__ = ["simulated_records"]


@keyword_arguments()
def simulated_records(model, *, point: float, frequency_hz, voltage, duration_s: float,
                      sample_rate_hz: float = 10_000.0, noise_m: float = 0.0, seed: int = 0,
                      label: str = "", source: str = "<simulated>") -> Records:
    """Displacement records of ``model`` at ``point`` for every (frequency, voltage) step.

    Parameters
    ----------
    model : piezobeam.rom.ReducedModel
        The n-mode Ritz model of eq. (25).
    point : float, keyword
        Measurement point x, m.
    frequency_hz, voltage : array_like, shape (r,), keyword
        Omega / 2 pi (Hz) and U0 (V) of each record (broadcast).
    duration_s : float
        Record length, s (rounded to whole periods, at least four).
    sample_rate_hz : float
        Approximate sample rate; each record samples a whole number N of points per period,
        N = round(rate / f), so its rate is N f.
    noise_m : float
        Standard deviation of the white noise added to w, m.
    seed : int
    label : str
        Curve label of the records.
    source : str
        Source name of the records (``source``, then ``step k``).

    Returns
    -------
    Records
        The drive U = U0 cos(Omega t) beside each response; t = 0 at rest, the first sample
        at t = 1 / f.
    """
    from ..integrate import simulate

    f, u = (np.ravel(a).astype(float) for a in np.broadcast_arrays(frequency_hz, voltage))
    if not (duration_s > 0 and sample_rate_hz > 0 and noise_m >= 0):
        raise PiezobeamError("duration_s and sample_rate_hz must be positive, noise_m non-negative")
    rng = np.random.default_rng(seed)
    out: list[Record | None] = [None] * f.size
    for fi in np.unique(f):  # one batch per frequency: the steps per period follow it
        idx = np.flatnonzero(f == fi)
        n_steps = max(int(round(sample_rate_hz / fi)), 16)
        periods = max(int(round(duration_s * fi)) // 2 * 2, 4)
        w = _chains(simulate, model, point, fi, u[idx], n_steps, periods)
        t = (np.arange(w.shape[1]) + n_steps) / (n_steps * fi)  # from period 2 (module docstring)
        for i, wi in zip(idx, w):
            out[i] = Record(response=wi + noise_m * rng.standard_normal(wi.size), quantity="displacement",
                            sample_rate_hz=n_steps * fi, start_s=float(t[0]), frequency_hz=float(fi),
                            voltage=float(u[i]), point=float(point), drive=u[i] * np.cos(2 * np.pi * fi * t),
                            source=source, label=label, step=int(i) + 1, unit="mm")
    return Records(tuple(r for r in out if r is not None), ())


def _chains(simulate, model, point, f, u, n_steps, periods):
    """w over periods 2 .. periods + 1 from rest (module docstring), shape (len(u), periods * n_steps)."""
    options = dict(periods=2, window=1, tol=None, steps_per_period=n_steps, harmonics=1, atol=0.0)
    shown, starts, state = [], [], None
    for _ in range(periods // 2):  # chain A shows periods 2, 4, ...; its first states start chain B
        run = simulate(model, frequency_hz=f, voltage=u, point=point, initial=state, **options)
        if not np.all(run.success):
            bad = int(np.flatnonzero(~np.asarray(run.success))[0])
            raise PiezobeamError(f"the time integration failed at {f:.5g} Hz, {u[bad]:g} V: {run.message[bad]}")
        shown.append(np.asarray(run.displacement_m))
        starts.append(np.concatenate([run.modal_coordinates[:, 0], run.modal_velocities[:, 0]], axis=-1))
        state = run.final_state
    # chain B, from the start of period 2k, shows period 2k + 1: all of them in one batch
    y0 = np.stack(starts)  # (periods / 2, runs, 2n)
    odd = simulate(model, frequency_hz=f, voltage=np.broadcast_to(u, y0.shape[:2]), point=point, initial=y0,
                   **options)
    return np.concatenate([np.concatenate([a, b], axis=-1) for a, b in zip(shown, odd.displacement_m)], axis=-1)
