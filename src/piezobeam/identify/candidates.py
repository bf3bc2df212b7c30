"""Candidate experiments: layouts, points, voltages, frequencies and what is recorded.

A :class:`Candidate` describes one experiment; :func:`layout` realises its patch layout on a
system (bottom-face layers shifted against the top ones, or top layers only);
:func:`default_candidates` is the set ranked when none is given; :func:`read_candidates`
reads a TOML file of them (docs/identification.md, section 9).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import DataError, PiezobeamError
from ..system import PiezoBeam
from .readers import check_keys, read_toml, tables

__all__ = ["Candidate", "RECORDS", "layout", "default_candidates", "read_candidates"]

#: What a candidate can record: the fundamental amplitude, its phase, the mean, 2 and 3 Omega.
RECORDS = ("amplitude", "phase", "mean", "2", "3")


@dataclass(frozen=True)
class Candidate:
    """One candidate experiment.

    Attributes
    ----------
    shift : float
        m; every bottom-face layer moved along the beam against the top one (a patch on both
        faces becomes two); ``one_sided`` keeps only the top-face layers.
    mode : int
        1-based mode excited.
    point : float or None
        Measurement point, m (default the system's, else 0.925 L).
    voltages : tuple of float
        U0, V, stepped up at every frequency.
    frequency_ratios, frequencies_hz : tuple of float
        Excitation frequencies as ratios to the layout's natural frequency of ``mode``, or
        absolute (Hz; then the ratios are ignored).
    record : tuple of str
        Any of :data:`RECORDS`.
    """

    name: str
    shift: float = 0.0
    one_sided: bool = False
    mode: int = 1
    point: float | None = None
    voltages: tuple = tuple(float(v) for v in np.linspace(10.0, 100.0, 10))
    frequency_ratios: tuple = (0.99, 1.01)
    frequencies_hz: tuple | None = None
    record: tuple = ("amplitude",)

    def __post_init__(self):
        bad = [r for r in self.record if r not in RECORDS]
        if bad or not self.record:
            raise PiezobeamError(f"candidate {self.name!r}: record: expected some of {', '.join(RECORDS)}, "
                                 f"got {', '.join(map(str, self.record)) or 'nothing'}")
        if "amplitude" not in self.record:
            object.__setattr__(self, "record", ("amplitude",) + tuple(self.record))
        if not self.voltages or any(not (np.isfinite(v) and v > 0) for v in self.voltages):
            raise PiezobeamError(f"candidate {self.name!r}: voltages must be positive finite numbers")
        freqs = self.frequencies_hz if self.frequencies_hz is not None else self.frequency_ratios
        if not freqs or any(not (np.isfinite(f) and f > 0) for f in freqs):
            raise PiezobeamError(f"candidate {self.name!r}: frequencies must be positive finite numbers")
        if not (isinstance(self.mode, (int, np.integer)) and self.mode >= 1):
            raise PiezobeamError(f"candidate {self.name!r}: mode must be a positive integer, got {self.mode!r}")
        if not np.isfinite(self.shift):
            raise PiezobeamError(f"candidate {self.name!r}: shift must be finite")

    def describe(self) -> str:
        """Layout, point, voltages, frequencies and record in one line."""
        lay = "one-sided" if self.one_sided else (f"bottom shifted {self.shift * 1e3:g} mm" if self.shift
                                                   else "as given")
        f = (", ".join(f"{v:g} Hz" for v in self.frequencies_hz) if self.frequencies_hz is not None
             else ", ".join(f"{r:g} f{self.mode}" for r in self.frequency_ratios))
        return (f"layout {lay}; mode {self.mode}; {len(self.voltages)} voltages "
                f"{min(self.voltages):g}-{max(self.voltages):g} V at {f}; records {'+'.join(self.record)}")


def layout(system: PiezoBeam, candidate: Candidate) -> PiezoBeam:
    """The system with the candidate's layout; PiezobeamError for a shift without bottom-face
    layers or off the beam, or a one-sided layout without top-face layers.
    """
    if not candidate.shift and not candidate.one_sided:
        return system
    patches = []
    for p in system.patches:
        faces = p.layer_faces()
        if "top" in faces:
            patches.append(replace(p, faces="top"))
        if "bottom" in faces and not candidate.one_sided:
            patches.append(replace(p, faces="bottom", start=p.start + candidate.shift))
    if candidate.shift and not any("bottom" in p.layer_faces() for p in system.patches):
        raise PiezobeamError(f"candidate {candidate.name!r}: shift: the system has no bottom-face layer to shift")
    if not patches:
        raise PiezobeamError(f"candidate {candidate.name!r}: one_sided: the system has no top-face layer")
    for p in patches:
        if p.start < 0 or p.end > system.beam.length:
            raise PiezobeamError(f"candidate {candidate.name!r}: shift: the shifted patch "
                                 f"({p.start * 1e3:g} to {p.end * 1e3:g} mm) leaves the beam")
    return replace(system, patches=tuple(patches))


def default_candidates(system: PiezoBeam, mode: int = 1) -> tuple[Candidate, ...]:
    """Layouts x records for ``system``: as given, bottom layers shifted by 1/7, 2/7 and 1/2 of
    the shortest patch, one-sided; each recording the amplitude, the amplitude and phase, or
    amplitude, phase, mean, 2 and 3 Omega.  Voltages 10-100 V, frequencies 0.99 and 1.01 f.
    """
    layouts = [("as given", 0.0, False)]
    lengths = [p.length for p in system.patches if "bottom" in p.layer_faces()]
    if lengths:
        lmin = min(lengths)
        for frac in (1 / 7, 2 / 7, 1 / 2):
            layouts.append((f"shift {frac * lmin * 1e3:.3g} mm", frac * lmin, False))
    if any("top" in p.layer_faces() for p in system.patches) and lengths:
        layouts.append(("one-sided", 0.0, True))
    records = [("amplitude",), ("amplitude", "phase"), ("amplitude", "phase", "mean", "2", "3")]
    out = []
    for label, shift, one in layouts:
        for rec in records:
            c = Candidate(f"{label}, {'+'.join(rec)}", shift=shift, one_sided=one, mode=mode, record=rec)
            try:
                layout(system, c)
            except PiezobeamError:
                continue  # a shift that leaves this beam is not a candidate here
            out.append(c)
    return tuple(out)


#: Key of a ``[[candidate]]`` table -> what it holds (:data:`.readers.TYPES`).
CANDIDATE_KEYS = {"name": "a string", "shift_mm": "a number", "one_sided": "true or false", "mode": "an integer",
                  "point_mm": "a number", "voltages_V": "a list of numbers", "frequency_ratios": "a list of numbers",
                  "frequencies_Hz": "a list of numbers", "record": "a list of names"}


def read_candidates(path) -> tuple[Candidate, ...]:
    """Candidates from a TOML file: ``[defaults]`` and one ``[[candidate]]`` table each, with the
    keys ``name`` (required), ``shift_mm``, ``one_sided``, ``mode``, ``point_mm``, ``voltages_V``,
    ``frequency_ratios`` or ``frequencies_Hz``, ``record``; DataError ``FILE:
    candidate[i].KEY: ...``.
    """
    doc = read_toml(path, {"defaults": "[defaults]", "candidate": "[[candidate]]"})
    defaults = doc.get("defaults", {})
    return tuple(_candidate(f"{path}: candidate[{i}]", {**defaults, **t})
                 for i, t in enumerate(tables(path, doc, "candidate")))


def _candidate(where: str, table: dict) -> Candidate:
    check_keys(where, table, CANDIDATE_KEYS, required=("name",))
    kw = {"name": table["name"], "shift": table.get("shift_mm", 0.0) * 1e-3,
          "one_sided": table.get("one_sided", False), "mode": table.get("mode", 1),
          "point": None if "point_mm" not in table else table["point_mm"] * 1e-3}
    for key, field in (("voltages_V", "voltages"), ("frequency_ratios", "frequency_ratios"),
                       ("frequencies_Hz", "frequencies_hz")):
        if key in table:
            kw[field] = tuple(float(v) for v in table[key])
    if "record" in table:
        kw["record"] = tuple(str(r) for r in table["record"])
    try:
        return Candidate(**kw)
    except PiezobeamError as err:
        raise DataError(f"{where}: {err}") from None
