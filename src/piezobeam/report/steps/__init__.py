"""The steps of the paper's study, registered in report order on import."""

from . import modes  # noqa: F401  (1) linear modes, section 4.1
from . import coefficients  # noqa: F401  (2) single-mode coefficients, eqs. (26)-(28)
from . import voltage  # noqa: F401  (3) amplitude vs voltage, Figs. 2-3
from . import backbone  # noqa: F401  (4) second-resonance backbone, Fig. 4
from . import verification  # noqa: F401  (5) Ritz vs FE vs time integration, Fig. 5
from . import frequency  # noqa: F401  (6) frequency responses with jumps, section 4.3
from . import spectra  # noqa: F401  (7) spectra of symmetric and shifted layouts, section 7
from . import identification  # noqa: F401  (8) identification round trip, section 5
from . import convergence  # noqa: F401  (9) mode-count convergence, section 5
