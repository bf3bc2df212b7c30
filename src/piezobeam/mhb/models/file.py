"""Reduced-model files: a model from elsewhere (modal data of an FE code, a paper's
equations) in the form the multi-harmonic balance consumes (docs/reduced-model.md).

    [reduced_model]
    mass = [[1.0]]            # n x n, symmetric positive definite
    damping = [[0.05]]        # n x n (default: zero)
    stiffness = [[1.0]]       # n x n, symmetric: the linear stiffness at U = 0
    output = [1.0]            # reported displacement = output . q (default: q[0])
    [[reduced_model.terms]]   # internal force: coefficient * prod_j q_j^powers[j] in equation `row`
    row = 0
    coefficient = 0.1
    powers = [3]
    [[reduced_model.excitation]]  # U cos(Omega t) * coefficient * prod_j q_j^powers[j] in equation `row`
    row = 0
    coefficient = 0.18
    powers = [0]

is M q'' + D q' + K q + sum(terms) = U cos(Omega t) sum(excitation).  The writer expands
a Ritz model's tensors (eq. 25) into such monomials.
"""

from __future__ import annotations

import itertools
import tomllib
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ConfigError, PiezobeamError
from ...results import Status

__all__ = ["read_reduced_model", "loads_reduced_model", "is_reduced_model_file", "ritz_terms",
           "export_reduced_model", "ExportResult", "SECTION"]

SECTION = "reduced_model"
_KEYS = ("mass", "damping", "stiffness", "output", "terms", "excitation")


def read_reduced_model(path):
    """Read a reduced-model file into a :class:`~piezobeam.mhb.model.PolynomialModel`.

    Parameters
    ----------
    path : str or Path
        A TOML file with a ``[reduced_model]`` table.

    Returns
    -------
    PolynomialModel

    Raises
    ------
    ConfigError
        One message naming the file and the key: unreadable file, TOML syntax, unknown or
        missing keys, non-square or mismatched matrices, a mass that is not symmetric
        positive definite, a row out of range, a power list of the wrong length,
        negative or non-integer powers.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError("file", f"cannot read: {err.strerror}", str(path)) from None
    return loads_reduced_model(text, source=str(path))


def loads_reduced_model(text: str, source: str | None = None):
    """Parse the TOML text of a reduced-model file (``source`` names it in errors)."""
    from ..model import PolynomialModel

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError("TOML", str(err), source) from None
    for key in doc:
        if key != SECTION:
            raise ConfigError(key, f"unknown key; a reduced-model file holds only [{SECTION}]", source)
    table = doc.get(SECTION)
    if not isinstance(table, dict):
        raise ConfigError(SECTION, "missing table" if table is None else "expected a table", source)
    for key in table:
        if key not in _KEYS:
            raise ConfigError(f"{SECTION}.{key}", f"unknown key; expected one of {', '.join(_KEYS)}", source)
    for key in ("mass", "stiffness"):
        if key not in table:
            raise ConfigError(f"{SECTION}.{key}", "missing", source)
    for key in ("terms", "excitation"):
        entries = table.get(key, [])
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise ConfigError(f"{SECTION}.{key}", f"expected an array of tables ([[{SECTION}.{key}]])", source)
    damping = table.get("damping")
    if damping is None:
        try:
            damping = np.zeros(np.shape(np.array(table["mass"], dtype=float)))
        except (TypeError, ValueError):  # a malformed mass: let its own check name it
            damping = table["mass"]
    return PolynomialModel(table["mass"], damping, table["stiffness"], terms=table.get("terms", []),
                           excitation=table.get("excitation", []), output=table.get("output"),
                           source=source, prefix=SECTION)


def is_reduced_model_file(path) -> bool:
    """True if ``path`` is a TOML file whose top level holds a ``[reduced_model]`` table."""
    try:
        doc = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False
    return isinstance(doc.get(SECTION), dict)


def _monomials(tensor: np.ndarray, n: int):
    """{(row, powers): coefficient} of sum_idx tensor[row, idx] prod q_idx (idx of any order)."""
    out: defaultdict[tuple[int, tuple[int, ...]], float] = defaultdict(float)
    degree = tensor.ndim - 1
    for index in itertools.product(range(n), repeat=degree):
        powers = tuple(np.bincount(np.array(index, dtype=int), minlength=n)) if degree else (0,) * n
        for row in range(n):
            value = tensor[(row,) + index]
            if value != 0.0:
                out[(row, powers)] += float(value)
    return out


def ritz_terms(rom):
    """A Ritz model's non-linear force and excitation as monomial terms.

    K2[p, p] + K3[p, p, p] become ``terms`` and F + G1 p + G2[p, p] become ``excitation``
    (eq. 25); terms that differ only by the order of their indices are summed.

    Parameters
    ----------
    rom : piezobeam.rom.ReducedModel

    Returns
    -------
    terms, excitation : list of dict
        ``{"row": int, "coefficient": float, "powers": list of n ints}``, sorted by row,
        then by total degree, highest power of q_0 first; exactly zero coefficients are
        left out.
    """
    n = rom.n

    def collect(*tensors):
        merged = defaultdict(float)
        for t in tensors:
            for key, value in _monomials(np.asarray(t, dtype=float), n).items():
                merged[key] += value
        order = lambda k: (k[0], sum(k[1]), tuple(-p for p in k[1]))  # noqa: E731
        keys = sorted((k for k, v in merged.items() if v != 0.0), key=order)
        return [{"row": int(r), "coefficient": merged[(r, p)], "powers": [int(x) for x in p]} for r, p in keys]

    return (collect(rom.quadratic, rom.cubic),
            collect(rom.forcing, rom.parametric_linear, rom.parametric_quadratic))


def _number(x) -> str:
    """A float in TOML that reads back bit for bit (repr is the shortest exact form)."""
    return repr(float(x))


def _matrix(name: str, a: np.ndarray) -> str:
    rows = ",\n".join("    [" + ", ".join(_number(x) for x in row) + "]" for row in a)
    return f"{name} = [\n{rows},\n]\n"


def _dumps(rom, output, terms, excitation) -> str:
    parts = [f"[{SECTION}]\n", _matrix("mass", rom.mass), _matrix("damping", rom.damping),
             _matrix("stiffness", rom.stiffness),
             "output = [" + ", ".join(_number(x) for x in output) + "]\n"]
    for key, entries in (("terms", terms), ("excitation", excitation)):
        for e in entries:
            parts.append(f"\n[[{SECTION}.{key}]]\nrow = {e['row']}\ncoefficient = {_number(e['coefficient'])}\n"
                         f"powers = [{', '.join(str(p) for p in e['powers'])}]\n")
    return "".join(parts)


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_reduced_model` wrote.

    Attributes
    ----------
    path : str
    n : int
        Number of coordinates.
    terms, excitation : int
        Number of monomials written to each list.
    point : float
        Reporting point, m.
    success : bool
    message : str
    status : piezobeam.results.Status
        SUCCESS (property; a file that cannot be written raises instead).
    counters : dict
        ``{"terms", "excitation"}``: the monomials written (property).
    """

    path: str
    n: int
    terms: int
    excitation: int
    point: float
    success: bool = True
    message: str = ""

    @property
    def status(self) -> Status:
        return Status.of(self.success, Status.NO_SOLUTION)

    @property
    def counters(self) -> dict[str, int]:
        return {"terms": self.terms, "excitation": self.excitation}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (docs/json.md)."""
        return {"path": self.path, "n": self.n, "terms": self.terms, "excitation": self.excitation,
                "point_m": self.point, "success": self.success, "status": self.status.value,
                "message": self.message}


def export_reduced_model(rom, point: float, path, *, overwrite: bool = False, title: str = "") -> ExportResult:
    """Write a Ritz model in the reduced-model file format.

    Parameters
    ----------
    rom : piezobeam.rom.ReducedModel
        The n-mode model (eq. 25); q in the file are its Ritz amplitudes p.
    point : float
        Reporting point x, m: ``output`` is Phi(x), so output . q is w(x) in m.
    path : str or Path
        File to write.
    overwrite : bool, default False
        Replace an existing file; otherwise an existing ``path`` is an error.
    title : str, optional
        Written as a comment at the top of the file, with the model's label.

    Returns
    -------
    ExportResult

    Raises
    ------
    PiezobeamError
        ``path`` exists and ``overwrite`` is False; a point off the beam.
    """
    path = Path(path)
    if getattr(rom, "inertia", None) is not None:
        raise PiezobeamError("geometry = \"inextensible\": the reduced-model file format has no terms in "
                             "velocity or acceleration for the longitudinal inertia")
    if path.exists() and not overwrite:
        raise PiezobeamError(f"{path}: exists; choose another file or allow overwriting (--force)")
    output = np.asarray(rom.shape_values(np.array([float(point)])), dtype=float)[:, 0]
    terms, excitation = ritz_terms(rom)
    header = [f"# {title}" if title else None,
              f"# Ritz model (eq. 25): {rom.label}" if rom.label else "# Ritz model (eq. 25)",
              f"# q = Ritz amplitudes of {rom.n} shape function(s); output = Phi(x = {float(point):g} m);"
              " U in V, SI units",
              ""]
    text = "\n".join(h for h in header if h is not None) + _dumps(rom, output, terms, excitation)
    path.write_text(text, encoding="utf-8")
    return ExportResult(path=str(path), n=rom.n, terms=len(terms), excitation=len(excitation),
                        point=float(point), message=f"wrote {len(terms)} terms and {len(excitation)} excitation terms")
