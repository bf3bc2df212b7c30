"""Geometric non-linearity of the beam beside the material one (docs/geometry.md).

The system file chooses the beam theory (``[beam] geometry``):

- ``"linear"`` -- the geometrically linear Euler-Bernoulli beam of the paper (default);
- ``"stretching"`` -- mid-plane stretching between axially restrained ends
  (clamped / pinned / sliding at both ends): the axial force of the averaged stretch,
  hardening (:mod:`.stretching`);
- ``"inextensible"`` -- one end held axially, the other free (cantilevers): the non-linear
  curvature and the longitudinal inertia, terms p^3, p^2 p'' and p p'^2 (:mod:`.inextensible`).

:func:`geometric_terms` turns either into additions to the Ritz tensors of eq. (25), from
the segmented beam's exact shape functions, patches included; :func:`piezobeam.rom.reduced_model`
adds them when the system asks for them.  :func:`compare_nonlinearities` sets the backbones of
a mode under geometry alone, material alone and both side by side (the paper's section-2
argument in numbers).
:func:`.fe.fe_stretching_model` and :func:`.fe_inextensible.fe_inextensible_model` put either
theory on the finite elements (the second discretisation); :func:`.orbit.periodic_response`
finds a forced periodic orbit by time integration for models with acceleration-dependent terms
(submodules, imported on use: the Ritz assembly imports this package).
"""

from .compare import VARIANTS, GeometryComparison, compare_nonlinearities, theory_for
from .terms import GeometricTerms, geometric_terms, material_linear, with_geometry

__all__ = ["GeometricTerms", "geometric_terms", "material_linear", "with_geometry",
           "GeometryComparison", "compare_nonlinearities", "theory_for", "VARIANTS"]
