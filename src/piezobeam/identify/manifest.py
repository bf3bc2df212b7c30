"""Experiment manifests: several experiments of one material, fitted jointly (TOML).

::

    [fit]                          # optional; the command line overrides it
    shared = ["youngs_modulus_1", "d31_1"]
    separate = ["alpha"]           # per experiment
    calibrate_frequency = false

    [[experiment]]
    name = "one-sided"
    data = "one-sided.csv"         # a harmonics table (piezobeam harmonics), relative to the manifest
    system = "beam.toml"           # optional: default --config, else the paper's set-up
    one_sided = true               # optional layout change, as a design-experiment candidate
    shift_mm = 0                   #   (bottom layers shifted by this much)
    model = "ritz"                 # ritz | hb | fe
    modes = 2                      # n (modes 1..n) or a list of 1-based modes
    harmonics = 3
    record = ["amplitude", "phase", "mean", "2", "3"]   # default: all the table holds

    [[experiment.sweep]]           # optional, repeatable: scalars of a measured sweep
    voltage_V = 100
    band_Hz = [15.2, 15.9]
    point_mm = 370                 # default: the table's point, else the system's
    jump_up_Hz = [15.533, 0.005]   # [value, standard error]; any of jump_up_Hz,
    jump_down_Hz = [15.504, 0.005] #   jump_down_Hz, peak_Hz, peak_mm
    peak_mm = [13.7, 0.1]

``data`` may be left out when sweeps are given.

Every problem is one line naming the file, the experiment and the key.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from .._textfiles import read_text
from ..errors import DataError, PiezobeamError
from ..system import PiezoBeam
from .candidates import Candidate, layout
from .experiments import Experiment
from .observations import read_harmonics
from .sweeps import SweepObservation

__all__ = ["read_manifest"]

_EXPERIMENT_KEYS = {"name", "data", "system", "one_sided", "shift_mm", "model", "modes", "harmonics", "record",
                    "material", "sweep"}
# sweep key -> (SweepObservation field, factor to SI)
_SWEEP_KEYS = {"jump_up_Hz": ("jump_up_hz", 1.0), "jump_down_Hz": ("jump_down_hz", 1.0),
               "peak_Hz": ("peak_hz", 1.0), "peak_mm": ("peak_m", 1e-3)}
_FIT_KEYS = {"shared", "separate", "calibrate_frequency"}


def read_manifest(path, convention: str | None = None, system=None) -> tuple[tuple, dict]:
    """The experiments of a manifest and its ``[fit]`` options (``shared``, ``separate``,
    ``calibrate_frequency``, present only if given); ``convention`` overrides every system's,
    ``system`` is that of experiments naming none (default the paper's set-up).  DataError
    naming the file, experiment and key (``manifest.toml: experiment[1].modes: ...``).
    """
    path = Path(path)
    try:
        doc = tomllib.loads(read_text(path))
    except tomllib.TOMLDecodeError as err:
        raise DataError(f"{path}: {err}") from None
    unknown = set(doc) - {"fit", "experiment"}
    if unknown:
        raise DataError(f"{path}: unknown section(s) {', '.join(sorted(unknown))}; expected [fit], [[experiment]]")
    options = dict(doc.get("fit", {}))
    bad = set(options) - _FIT_KEYS
    if bad:
        raise DataError(f"{path}: fit: unknown key(s) {', '.join(sorted(bad))}; "
                        f"expected {', '.join(sorted(_FIT_KEYS))}")
    tables = doc.get("experiment", [])
    if not isinstance(tables, list) or not tables:
        raise DataError(f"{path}: no [[experiment]] tables")
    return tuple(_experiment(path, i, t, convention, system) for i, t in enumerate(tables)), options


def _experiment(path: Path, i: int, table: dict[str, Any], convention, default) -> Experiment:
    where = f"{path}: experiment[{i}]"
    bad = set(table) - _EXPERIMENT_KEYS
    if bad:
        raise DataError(f"{where}: unknown key(s) {', '.join(sorted(bad))}; "
                        f"expected {', '.join(sorted(_EXPERIMENT_KEYS))}")
    if "data" not in table and not table.get("sweep"):
        raise DataError(f"{where}: data: a harmonics table (CSV) is needed (or sweeps)")
    from ..system import default_system, load

    name = str(table.get("name", f"experiment{i + 1}"))
    try:
        system = (load(path.parent / table["system"]) if "system" in table else
                  default if default is not None else default_system())
        if not isinstance(system, PiezoBeam):
            raise DataError(f"{where}: system: a piezo-beam system file is needed, got a {type(system).__name__}")
        if convention is not None:
            system = system.with_convention(convention)
        shift = _number(table.get("shift_mm", 0.0), where, "shift_mm") * 1e-3
        system = layout(system, Candidate(name, shift=shift, one_sided=bool(table.get("one_sided", False))))
        modes = table.get("modes", 1)
        record = table.get("record")
        data = read_harmonics(path.parent / table["data"]) if "data" in table else None
        point = float(data.point[0]) if data is not None else system.measurement_point
        sweeps = tuple(_sweep(f"{where}.sweep[{j}]", t, point) for j, t in enumerate(table.get("sweep", [])))
        return Experiment(name, system, data, model=str(table.get("model", "ritz")),
                          modes=modes if isinstance(modes, int) else tuple(modes), harmonics=table.get("harmonics", 3),
                          record=None if record is None else tuple(str(r) for r in record),
                          material=table.get("material"), sweeps=sweeps)
    except DataError:
        raise
    except (PiezobeamError, TypeError, ValueError) as err:
        raise DataError(f"{where}: {err}") from None


def _sweep(where, table, point) -> SweepObservation:
    if not isinstance(table, dict):
        raise DataError(f"{where}: expected a table")
    bad = set(table) - set(_SWEEP_KEYS) - {"voltage_V", "band_Hz", "point_mm"}
    if bad:
        raise DataError(f"{where}: unknown key(s) {', '.join(sorted(bad))}")
    for key in ("voltage_V", "band_Hz"):
        if key not in table:
            raise DataError(f"{where}: {key} is needed")
    band = table["band_Hz"]
    if not (isinstance(band, list) and len(band) == 2):
        raise DataError(f"{where}: band_Hz: expected [lowest, highest]")
    point = _number(table["point_mm"], where, "point_mm") * 1e-3 if "point_mm" in table else point
    if point is None:
        raise DataError(f"{where}: point_mm: the measurement point is needed (no table, no system point)")
    given = {}
    for key, (name, factor) in _SWEEP_KEYS.items():
        if key in table:
            pair = table[key]
            if not (isinstance(pair, list) and len(pair) == 2):
                raise DataError(f"{where}: {key}: expected [value, standard error]")
            given[name] = tuple(_number(v, where, key) * factor for v in pair)
    try:
        return SweepObservation(_number(table["voltage_V"], where, "voltage_V"),
                                tuple(_number(v, where, "band_Hz") for v in band), point, **given)
    except PiezobeamError as err:
        raise DataError(f"{where}: {err}") from None


def _number(value, where, key) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DataError(f"{where}: {key}: expected a number, got {value!r}")
    return float(value)
