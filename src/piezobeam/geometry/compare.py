"""Geometry or material? The backbone of a mode under each non-linearity alone and both together.

The paper (section 2) rules out the beam's own geometric non-linearity in words; this puts
numbers on it.  Three Ritz models of the same system differ only in what is non-linear:

- ``geometry``  -- the beam theory of the supports, the material law made linear
  (:func:`~piezobeam.geometry.material_linear`);
- ``material``  -- the weak-field material law, the beam geometrically linear (the paper's model);
- ``both``      -- the two together.

Each gets its free, undamped backbone (:func:`piezobeam.mhb.backbone`, the excitation and
damping dropped), and the relative frequency shift (f(A) - f0) / f0 is read off at the
requested harmonic-1 amplitudes A at the reporting point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import PiezobeamError
from ..results import ResultMixin, Status, json_value, new_axes
from ..system.model import PiezoBeam, require_system
from .terms import material_linear, with_geometry

__all__ = ["GeometryComparison", "compare_nonlinearities", "VARIANTS", "theory_for"]

VARIANTS = ("geometry", "material", "both")
COUPLING_RATIO = 0.02   # higher harmonics / fundamental above which a backbone is flagged as coupled


def theory_for(system: PiezoBeam) -> str:
    """The system's non-linear beam theory, else the one its supports admit (a free end: inextensible)."""
    if system.beam.geometry != "linear":
        return system.beam.geometry
    return "inextensible" if "free" in (system.beam.left, system.beam.right) else "stretching"


@dataclass(frozen=True, eq=False)
class GeometryComparison(ResultMixin):
    """Backbones of one mode under geometry alone, material alone and both.

    Attributes
    ----------
    theory : str
        The beam theory of the ``geometry`` and ``both`` models.
    mode : int
        0-based index of the mode.
    point : float
        Reporting point, m.
    amplitude_m : ndarray, shape (K,)
        Harmonic-1 amplitudes at the point where the shifts are read, m.
    linear_frequency_hz : dict of str to float
        f0 of the mode in each model (they differ only where stretching restrains a shifted
        neutral axis, docs/geometry.md).
    shift_percent : dict of str to ndarray, shape (K,)
        100 (f(A) - f0) / f0 for each of :data:`VARIANTS`, f0 the model's own linear frequency
        (NaN beyond a backbone's reach).
    peak_strain : ndarray, shape (K,)
        Peak ceramic strain on the ``both`` backbone at those amplitudes (NaN without ceramic).
    harmonic_ratio : dict of str to ndarray, shape (K,)
        Largest higher harmonic (2..H) at the point over the fundamental, on each backbone at
        those amplitudes: a few per cent marks an internal resonance with a higher mode
        bending the backbone (docs/geometry.md), not a shift of the mode alone.
    backbones : dict of str to SteadyPath
    success : bool
        Every backbone reached the largest amplitude.
    message : str
    nfev, steps : int
        Residual evaluations and continuation steps of the three backbones together (also as
        ``counters``).
    status : piezobeam.results.Status
        SUCCESS, else the status of the first backbone that failed, or NOT_CONVERGED when the
        backbones ended as they should short of the largest amplitude (property).
    """

    theory: str
    mode: int
    point: float
    amplitude_m: np.ndarray
    linear_frequency_hz: dict
    shift_percent: dict
    peak_strain: np.ndarray
    harmonic_ratio: dict
    backbones: dict = field(repr=False)
    success: bool
    message: str
    nfev: int
    steps: int

    _counters: ClassVar[tuple[str, ...]] = ("nfev", "steps")

    def __post_init__(self):
        super().__post_init__()
        for table in (self.shift_percent, self.harmonic_ratio):
            for name, values in table.items():
                table[name] = values.view()
                table[name].setflags(write=False)

    @property
    def status(self) -> Status:
        failed = (p.status for p in self.backbones.values() if p.status is not Status.SUCCESS)
        return Status.of(self.success, next(failed, Status.NOT_CONVERGED))

    def ratio(self) -> np.ndarray:
        """shift(geometry) / shift(material) at each amplitude, shape (K,)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.shift_percent["geometry"] / self.shift_percent["material"]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the backbones' own ``to_dict`` under ``backbones``)."""
        return json_value({"theory": self.theory, "mode": self.mode, "point_m": self.point,
                           "amplitude_m": self.amplitude_m, "linear_frequency_hz": dict(self.linear_frequency_hz),
                           "shift_percent": self.shift_percent, "peak_strain": self.peak_strain,
                           "harmonic_ratio": self.harmonic_ratio, "backbones": self.backbones,
                           **self._core(), **self.counters})

    def plot(self, ax: Any = None) -> Any:
        """The three backbones: amplitude (mm) against frequency shift (%); returns the Axes."""
        ax = new_axes(ax, (5.0, 3.6))
        f0 = self.linear_frequency_hz
        styles = {"geometry": ("C0", "--"), "material": ("C3", "-."), "both": ("k", "-")}
        for name, path in self.backbones.items():
            color, ls = styles[name]
            ax.plot(100 * (path.frequency_hz / f0[name] - 1), path.amplitude_m * 1e3, ls, color=color,
                    label={"geometry": f"geometry alone ({self.theory})", "material": "material alone",
                           "both": "both"}[name])
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel(f"frequency shift from {f0['material']:.2f} Hz (%)")
        ax.set_ylabel(f"amplitude at x = {self.point * 1e3:.0f} mm (mm)")
        ax.legend(fontsize=7)
        return ax


def compare_nonlinearities(system: PiezoBeam, *, mode: int, amplitudes_m, point: float | None = None,
                           shape_functions=(0, 1, 2), harmonics="auto", theory: str | None = None):
    """Backbones of ``mode`` with geometry alone, material alone and both (see the module docstring).

    Parameters
    ----------
    system : PiezoBeam
        Its material law and supports; ``system.beam.geometry`` is overridden per variant.
    mode : int
        0-based mode index (mode 1 is 0); must be among ``shape_functions``.
    amplitudes_m : array_like, shape (K,)
        Harmonic-1 amplitudes at ``point`` where the shifts are read, m (positive).
    point : float, optional
        Reporting point, m; default ``system.default_point``.
    shape_functions : sequence of int
        0-based indices of the Ritz shape functions of the three models.
    harmonics : int or "auto"
        Harmonics of the balance (as for :func:`piezobeam.mhb.backbone`).
    theory : {'stretching', 'inextensible'}, optional
        Default :func:`theory_for` (``system``).

    Returns
    -------
    GeometryComparison

    Raises
    ------
    PiezobeamError
        For bad amplitudes, a mode not among the shape functions, or a theory the supports
        do not admit (ConfigError naming ``beam.geometry``).
    """
    from ..mhb import backbone
    from ..mhb.backbone import linear_mode
    from ..mhb.models import ritz_model
    from ..rom import reduced_model

    system = require_system(system)
    amps = np.atleast_1d(np.asarray(amplitudes_m, dtype=float))
    if amps.ndim != 1 or amps.size == 0 or not np.all(np.isfinite(amps)) or np.any(amps <= 0):
        raise PiezobeamError(f"amplitudes_m: expected positive amplitudes in m, got {amplitudes_m!r}")
    funcs = tuple(shape_functions)
    if mode not in funcs:
        raise PiezobeamError(f"mode: mode index {mode!r} is not among the shape functions {list(funcs)}")
    theory = theory or theory_for(system)
    point = system.default_point if point is None else system.check_point(point, "point")
    systems = {"geometry": with_geometry(material_linear(system), theory),
               "material": with_geometry(system, "linear"),
               "both": with_geometry(system, theory)}
    k = funcs.index(mode)
    paths, models = {}, {}
    for name, s in systems.items():
        models[name] = ritz_model(reduced_model(s, modes=funcs), point=point)
        paths[name] = backbone(models[name], mode=k, harmonics=harmonics, amplitude_max=1.02 * amps.max())
    f0 = {name: linear_mode(m, k)[0] / (2 * np.pi) for name, m in models.items()}
    shifts = {name: 100 * (_read(p, amps, "frequency_hz") / f0[name] - 1) for name, p in paths.items()}
    strain = _read(paths["both"], amps, "peak_strain")
    ratios = {name: _read(p, amps, _higher_harmonics(p)) for name, p in paths.items()}
    short = [n for n, p in paths.items() if not (p.success and p.amplitude_m.max() >= amps.max())]
    message = "; ".join(f"{n}: {p.message}" for n, p in paths.items())
    coupled = [f"{n} ({np.nanmax(r):.1%})" for n, r in ratios.items() if np.nanmax(r, initial=0.0) > COUPLING_RATIO]
    if coupled:
        message = (f"higher harmonics above {COUPLING_RATIO:.0%} of the fundamental, an internal resonance "
                   f"bending the backbone: {', '.join(coupled)}; ") + message
    return GeometryComparison(
        theory=theory, mode=int(mode), point=float(point), amplitude_m=amps, linear_frequency_hz=f0,
        shift_percent=shifts, peak_strain=strain, harmonic_ratio=ratios, backbones=paths, success=not short,
        message=(f"backbone short of {amps.max():g} m: {', '.join(short)}; " if short else "") + message,
        nfev=sum(p.nfev for p in paths.values()), steps=sum(p.steps for p in paths.values()))


def _higher_harmonics(path) -> np.ndarray:
    """max over k >= 2 of harmonic k / harmonic 1 at the point, shape (P,)."""
    h = np.asarray(path.harmonics_m, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return h[:, 2:].max(axis=1, initial=0.0) / h[:, 1]


def _read(path, amplitudes: np.ndarray, what) -> np.ndarray:
    """``path.<what>`` (or the array ``what``, one value per point) at the amplitudes,
    interpolated along the path's rising part (NaN beyond)."""
    a = path.amplitude_m
    rising = np.concatenate([[True], np.diff(a) > 0])
    stop = int(np.argmin(rising)) if not rising.all() else a.size
    values = getattr(path, what) if isinstance(what, str) else what
    a, y = a[:stop], np.asarray(values, dtype=float)[:stop]
    out = np.interp(amplitudes, a, y, left=np.nan, right=np.nan)
    return out
