"""Steady-state harmonics of time records: transient found and discarded, exact on whole periods.

Per record (docs/records.md):

1. Omega: the stated frequency; with a drive channel, the drive's rising zero crossings
   give it, refined twice by the drift of the drive's fundamental phase between the two
   halves (whole periods each) of the record (a frequency error dOmega turns the phase
   by dOmega dt).
2. Settling: the record is cut into windows of whole periods; the harmonics 0..H of each
   are fitted and compared with those of the last window.  The record has settled from the
   first window after which every window agrees with the last within
   ``tol`` |c| + 3 sigma sqrt((2 + 8H)/n_w) (the second term: what noise of standard
   deviation sigma makes two fits of n_w samples differ by).  Earlier windows are discarded,
   and ``margin`` times as many periods again (at most half of the settled part, and at
   least ``min_periods`` kept): where the
   noise decides, the transient's tail is still of the order of one window's noise, which
   the longer final fit would resolve.
3. The harmonics are fitted on the whole periods that remain (least squares, exact for a
   whole number of periods), with standard errors from the residual.  The drift reported is
   the relative difference between the fits of the first and second half of that part.
4. Velocity and acceleration become displacement harmonics by dividing by (i k Omega)^n;
   phases are taken relative to the drive, phi_k - k theta (theta the drive's phase).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import DataError, PiezobeamError
from .clipping import clipped
from .fourier import design, fit_window, fit_windows, polar
from .record import Record, Records
from .result import HarmonicsTable, RecordHarmonics
from .steps import rising_crossings

__all__ = ["extract_harmonics", "REFERENCES"]

#: Phase references: the drive channel, the record's time origin (U = U0 cos Omega t at
#: t = 0, e.g. a triggered acquisition or a simulation), or 'auto' (the drive where there
#: is one, else no phases).
REFERENCES = ("auto", "drive", "time")


def extract_harmonics(records, *, harmonics: int = 3, reference: str = "auto", tol: float = 1e-3,
                      min_periods: int = 4, window_periods: int | None = None,
                      margin: float = 0.5) -> HarmonicsTable:
    """Steady-state displacement harmonics 0..H of every record (module docstring).

    Parameters
    ----------
    records : Records, Record or sequence of Record
        From :func:`~piezobeam.records.read_records`.
    harmonics : int
        Highest harmonic H (>= 1).
    reference : {'auto', 'drive', 'time'}
        What phases are relative to (:data:`REFERENCES`); 'drive' needs a drive channel in
        every record.
    tol : float
        Relative settling tolerance on the harmonics (beside the noise allowance).
    min_periods : int
        Fewest whole periods a steady-state fit may use (>= 2).
    window_periods : int, optional
        Periods per settling window; default about a fortieth of the record (>= 1).
    margin : float
        Periods discarded beyond the settling point, as a fraction of those before it.

    Returns
    -------
    HarmonicsTable
        ``success`` False when a record did not settle (it is still reported, with the last
        ``min_periods`` periods fitted).

    Raises
    ------
    DataError
        Naming the file and line: too few periods, clipped samples in the steady part, no
        drive channel for ``reference='drive'``.
    PiezobeamError
        For invalid options.

    Examples
    --------
    >>> import numpy as np
    >>> from piezobeam.records import Record
    >>> t = np.arange(4000) / 2000.0
    >>> w = 1e-3 * np.cos(2 * np.pi * 10 * t - 0.3) + 2e-4 * np.cos(2 * np.pi * 30 * t)
    >>> rec = Record(response=w, quantity="displacement", sample_rate_hz=2000.0, start_s=0.0,
    ...              frequency_hz=10.0, voltage=5.0)
    >>> table = extract_harmonics([rec], reference="time")
    >>> np.round(np.abs(table.amplitude[0]) * 1e3, 6).tolist(), round(float(table.phase[0, 1]), 6)
    ([0.0, 1.0, 0.0, 0.2], -0.3)
    """
    _check(harmonics, reference, tol, min_periods, window_periods)
    if not (math.isfinite(margin) and margin >= 0):
        raise PiezobeamError(f"margin must be finite and non-negative, got {margin!r}")
    if isinstance(records, Record):
        records = [records]
    warnings = list(records.warnings) if isinstance(records, Records) else []
    options = (int(harmonics), reference, tol, int(min_periods), window_periods, float(margin))
    rows = [_one(r, *options, warnings) for r in records]
    if not rows:
        raise DataError("no records to extract harmonics from")
    return HarmonicsTable.build(rows, int(harmonics), reference, tuple(warnings))


def _check(harmonics, reference, tol, min_periods, window_periods) -> None:
    if int(harmonics) != harmonics or harmonics < 1:
        raise PiezobeamError(f"harmonics must be a positive integer, got {harmonics!r}")
    if reference not in REFERENCES:
        raise PiezobeamError(f"reference must be one of {', '.join(REFERENCES)}, got {reference!r}")
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise PiezobeamError(f"tol must lie in (0, 1), got {tol!r}")
    if int(min_periods) != min_periods or min_periods < 2:
        raise PiezobeamError(f"min_periods must be an integer of at least 2, got {min_periods!r}")
    if window_periods is not None and (int(window_periods) != window_periods or window_periods < 1):
        raise PiezobeamError(f"window_periods must be a positive integer, got {window_periods!r}")


def _frequency(record: Record, warnings: list) -> float:
    """Omega / 2 pi: stated, or from the drive (crossings, then the phase drift)."""
    stated = record.frequency_hz
    if record.drive is None:
        return stated
    u, rate = record.drive, record.sample_rate_hz
    level = np.nanpercentile(np.abs(u), 99.0)
    cross = rising_crossings(u, 0.1 * level) if level > 0 else np.empty(0)
    if cross.size < 3:
        return stated
    f = rate / np.median(np.diff(cross))
    t = np.arange(u.size) / rate
    for _ in range(2):  # two halves of whole periods each
        halves = int(u.size / rate * f) // 2
        if halves < 1:
            break
        bounds = [int(math.ceil(j * halves * rate / f - 1e-9)) for j in range(3)]
        fits = fit_windows(design(t, 2 * np.pi * f, 1), u, bounds)
        if fits[0] is None or fits[1] is None:
            break
        dphi = np.angle(fits[1].phasors[1] / fits[0].phasors[1])
        f += dphi / (2 * np.pi * (t[bounds[1]] - t[0]))  # the halves' centres are this far apart
    if math.isfinite(stated) and abs(f - stated) > 1e-3 * stated:
        warnings.append(f"{record.where()}: {record.context}the drive runs at {f:.6g} Hz, stated "
                        f"{stated:.6g} Hz; the drive's frequency is used")
    return float(f)


def _windows(n_periods: int, window_periods: int | None) -> int:
    return window_periods if window_periods is not None else max(1, n_periods // 40)


def _settled_start(record, columns, starts, w, harmonics, tol) -> int:
    """Index of the first settling window (module docstring, step 2)."""
    fits = fit_windows(columns[:starts[-1]], record.response[:starts[-1]], starts)
    last = next((f for f in reversed(fits) if f is not None), None)
    if last is None:
        return 0
    sigma = np.median([f.sigma for f in fits[len(fits) // 2:] if f is not None])
    scale = max(float(np.linalg.norm(last.phasors)), 1e-300)
    limit = tol + 3.0 * sigma * math.sqrt((2 + 8 * harmonics) / last.samples) / scale
    start = len(fits) - 1
    for j in range(len(fits) - 1, -1, -1):
        f = fits[j]
        if f is not None and np.linalg.norm(f.phasors - last.phasors) / scale > limit:
            break
        start = j
    return start


def _one(record: Record, harmonics, reference, tol, min_periods, window_periods, margin,
         warnings) -> RecordHarmonics:
    if reference == "drive" and record.drive is None:
        raise DataError(f"{record.where()}: {record.context}phases relative to the drive were asked for, "
                        "but the record has no drive channel (a drive_V column)")
    f = _frequency(record, warnings)
    rate, n = record.sample_rate_hz, len(record)
    omega, period = 2 * np.pi * f, 1.0 / f
    if 2 * harmonics * f >= rate:
        raise DataError(f"{record.where()}: {record.context}harmonic {harmonics} of {f:g} Hz is beyond the "
                        f"Nyquist frequency ({rate / 2:g} Hz)")
    total = int(math.floor(n / rate / period + 1e-9))
    if total < min_periods:
        raise DataError(f"{record.where()}: {record.context}only {n / rate / period:.3g} periods of {f:.6g} Hz "
                        f"recorded ({n / rate:.3g} s); at least {min_periods} whole periods are needed")
    tau = np.arange(n) / rate
    columns = design(tau, omega, harmonics)
    w = _windows(total, window_periods)
    sample = lambda periods: int(math.ceil(periods * period * rate - 1e-9))  # noqa: E731
    starts = [sample(j * w) for j in range(total // w + 1)]
    first = _settled_start(record, columns, starts, w, harmonics, tol) * w
    settled = total - first >= min_periods
    if settled:  # the margin, taking at most half of what settled and leaving min_periods
        extra = min(int(math.ceil(margin * first)), (total - first) // 2, total - first - min_periods)
        first += max(extra, 0)
    else:
        first = total - min_periods
    used = total - first
    a, b = sample(first), sample(first + used)
    _clipping(record, a, b, rate / f, warnings)
    fit = fit_window(columns[a:b], record.response[a:b])
    if fit is None:
        raise DataError(f"{record.where(a)}: {record.context}too few valid samples in the steady part")
    half = sample(first + used // 2)
    first_half, second_half = fit_windows(columns[a:b], record.response[a:b], [0, half - a, b - a])
    drift = float("nan")
    if first_half is not None and second_half is not None:
        scale = max(float(np.linalg.norm(fit.phasors)), 1e-300)
        drift = float(np.linalg.norm(first_half.phasors - second_half.phasors) / scale)
        noise = 3.0 * fit.sigma * math.sqrt((2 + 8 * harmonics) / first_half.samples) / scale
        settled = settled and drift <= tol + noise
    return _harmonics(record, fit, columns, a, b, f, harmonics, reference, drift, settled, first, used)


def _clipping(record: Record, a: int, b: int, samples_per_period: float, warnings: list) -> None:
    for name, values in (("response", record.response), ("drive", record.drive)):
        if values is None:
            continue
        mask = clipped(values, samples_per_period)
        if not mask.any():
            continue
        label = record.quantity if name == "response" else "drive"
        idx = np.flatnonzero(mask)
        inside = idx[(idx >= a) & (idx < b)]
        if inside.size:
            raise DataError(f"{record.where(int(inside[0]))}: {record.context}{label} clipped: {inside.size} "
                            f"samples flat at the extreme {values[inside[0]]:.6g} (SI) in the steady part; "
                            "the harmonics would be wrong (reduce the gain or widen the range)")
        warnings.append(f"{record.where(int(idx[0]))}: {record.context}{idx.size} clipped {label} samples, "
                        "all in the discarded transient")


def _harmonics(record, fit, columns, a, b, f, harmonics, reference, drift, settled, first, used):
    amp, phase, se_amp, se_phase = polar(fit)
    omega = 2 * np.pi * f
    n = record.derivative
    k = np.arange(harmonics + 1)
    if n:  # X_w = X / (i k Omega)^n
        scale = (k[1:] * omega) ** float(n)
        amp[1:], se_amp[1:] = amp[1:] / scale, se_amp[1:] / scale
        phase[1:] = phase[1:] - n * np.pi / 2
        amp[0] = se_amp[0] = np.nan  # the mean of w is not in its derivative
    drive_amp, drive_phase, se_drive = np.nan, 0.0, 0.0
    if record.drive is not None:
        dfit = fit_window(columns[a:b], record.drive[a:b])
        if dfit is not None:
            d_amp, d_phase, d_se_amp, d_se_phase = polar(dfit)
            drive_amp, drive_phase, se_drive = d_amp[1], d_phase[1], d_se_phase[1]
    use_drive = reference == "drive" or (reference == "auto" and record.drive is not None)
    if use_drive:
        phase[1:] = phase[1:] - k[1:] * drive_phase
        se_phase[1:] = np.hypot(se_phase[1:], k[1:] * se_drive)
    elif reference == "time":  # the fit's origin is the record's first sample
        phase[1:] = phase[1:] - k[1:] * omega * record.start_s
    else:
        phase[1:] = se_phase[1:] = np.nan
    phase[1:] = np.angle(np.exp(1j * phase[1:]))
    voltage = record.voltage if math.isfinite(record.voltage) else drive_amp
    return RecordHarmonics(
        source=record.source, line=int(record.lines[0]), step=record.step, label=record.label,
        kind=record.kind, mode=record.mode, quantity=record.quantity, unit=record.unit,
        frequency_hz=f, stated_frequency_hz=record.frequency_hz, voltage=float(voltage),
        drive_amplitude=float(drive_amp), point=record.point, amplitude=amp, phase=phase,
        amplitude_se=se_amp, phase_se=se_phase, noise=fit.sigma, drift=drift, settled=bool(settled),
        periods_used=int(used), periods_discarded=int(first), samples_used=fit.samples,
        transient_s=first / f)
