"""Finite-element verification of the Ritz model (section 6): cubic Hermite beam elements.

- :func:`build_mesh`, :class:`Mesh` -- element boundaries at every patch edge; the paper's
  mesh (3 elements per patch, 10 elsewhere), N elements, or an element size
- :class:`FEModel` -- sparse M, K, D, load per volt; f_int(q, U), K_T(q, U), Pi(q, U)
- :func:`fe_modes` -> :class:`FEModes` -- natural frequencies and mode shapes
- :func:`static_response`, :func:`harmonic_response` -- linear responses
- :func:`fe_response` -> :class:`FEResponse` -- non-linear steady state by Newmark
  integration; :func:`amplitude_curve` over voltages
- :func:`harmonic_balance` -> :class:`FEHarmonicBalance` -- balance on the FE DOFs
- :func:`compare`, :func:`ritz_vs_fe` -> :class:`Comparison` -- Ritz vs FE (Fig. 5)
"""

from .compare import Comparison, compare, ritz_amplitudes, ritz_vs_fe
from .harmonic import FEHarmonicBalance, harmonic_balance
from .linear import harmonic_response, static_response
from .mesh import Mesh, allocate, build_mesh
from .model import FEModel
from .modes import FEModes, fe_modes, rigid_mode_count
from .response import FEResponse, amplitude_curve, fe_response

__all__ = [
    "Mesh", "build_mesh", "allocate", "FEModel",
    "FEModes", "fe_modes", "rigid_mode_count",
    "static_response", "harmonic_response",
    "FEResponse", "fe_response", "amplitude_curve",
    "FEHarmonicBalance", "harmonic_balance",
    "Comparison", "compare", "ritz_vs_fe", "ritz_amplitudes",
]
