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

from pathlib import Path
from typing import Any

from ..errors import DataError, PiezobeamError
from ..system import PiezoBeam
from .candidates import Candidate, layout
from .experiments import Experiment
from .observations import read_harmonics
from .readers import check_keys, read_toml, tables
from .sweeps import SweepObservation

__all__ = ["read_manifest"]

#: Key of an ``[[experiment]]``, its ``[[experiment.sweep]]`` and of ``[fit]`` -> what it
#: holds (:data:`.readers.TYPES`).
EXPERIMENT_KEYS = {"name": "a string", "data": "a string", "system": "a string", "one_sided": "true or false",
                   "shift_mm": "a number", "model": "a string", "modes": "an integer or a list of integers",
                   "harmonics": "an integer", "record": "a list of names", "material": "a string",
                   "sweep": "a list of tables"}
SWEEP_KEYS = {"voltage_V": "a number", "band_Hz": "[lowest, highest]", "point_mm": "a number",
              "jump_up_Hz": "[value, standard error]", "jump_down_Hz": "[value, standard error]",
              "peak_Hz": "[value, standard error]", "peak_mm": "[value, standard error]"}
FIT_KEYS = {"shared": "a list of names", "separate": "a list of names", "calibrate_frequency": "true or false"}
# sweep key -> (SweepObservation field, factor to SI)
_FEATURES = {"jump_up_Hz": ("jump_up_hz", 1.0), "jump_down_Hz": ("jump_down_hz", 1.0),
             "peak_Hz": ("peak_hz", 1.0), "peak_mm": ("peak_m", 1e-3)}


def read_manifest(path, convention: str | None = None, system=None) -> tuple[tuple, dict]:
    """The experiments of a manifest and its ``[fit]`` options (``shared``, ``separate``,
    ``calibrate_frequency``, present only if given); ``convention`` overrides every system's,
    ``system`` is that of experiments naming none (default the paper's set-up).  DataError
    naming the file, experiment and key (``manifest.toml: experiment[1].modes: ...``).
    """
    path = Path(path)
    doc = read_toml(path, {"fit": "[fit]", "experiment": "[[experiment]]"})
    options = dict(check_keys(f"{path}: fit", doc.get("fit", {}), FIT_KEYS))
    return tuple(_experiment(path, i, t, convention, system)
                 for i, t in enumerate(tables(path, doc, "experiment"))), options


def _experiment(path: Path, i: int, table: dict[str, Any], convention, default) -> Experiment:
    where = f"{path}: experiment[{i}]"
    check_keys(where, table, EXPERIMENT_KEYS)
    if "data" not in table and not table.get("sweep"):
        raise DataError(f"{where}: data: a harmonics table (CSV) is needed (or sweeps)")
    from ..system import default_system, load

    name = table.get("name", f"experiment{i + 1}")
    try:
        system = (load(path.parent / table["system"]) if "system" in table else
                  default if default is not None else default_system())
        if not isinstance(system, PiezoBeam):
            raise DataError(f"{where}: system: a piezo-beam system file is needed, got a {type(system).__name__}")
        if convention is not None:
            system = system.with_convention(convention)
        shift = table.get("shift_mm", 0.0) * 1e-3
        system = layout(system, Candidate(name, shift=shift, one_sided=table.get("one_sided", False)))
        modes = table.get("modes", 1)
        record = table.get("record")
        data = read_harmonics(path.parent / table["data"]) if "data" in table else None
        point = float(data.point[0]) if data is not None else system.measurement_point
        sweeps = tuple(_sweep(f"{where}.sweep[{j}]", t, point) for j, t in enumerate(table.get("sweep", [])))
        return Experiment(name, system, data, model=table.get("model", "ritz"),
                          modes=modes if isinstance(modes, int) else tuple(modes), harmonics=table.get("harmonics", 3),
                          record=None if record is None else tuple(str(r) for r in record),
                          material=table.get("material"), sweeps=sweeps)
    except DataError:
        raise
    except (PiezobeamError, TypeError, ValueError) as err:
        raise DataError(f"{where}: {err}") from None


def _sweep(where, table, point) -> SweepObservation:
    check_keys(where, table, SWEEP_KEYS, required=("voltage_V", "band_Hz"))
    point = table["point_mm"] * 1e-3 if "point_mm" in table else point
    if point is None:
        raise DataError(f"{where}.point_mm: the measurement point is needed (no table, no system point)")
    given = {name: tuple(float(v) * factor for v in table[key])
             for key, (name, factor) in _FEATURES.items() if key in table}
    try:
        return SweepObservation(float(table["voltage_V"]), tuple(float(v) for v in table["band_Hz"]), point, **given)
    except PiezobeamError as err:
        raise DataError(f"{where}: {err}") from None
