"""System description: beam, patches, materials, damping; files; cross-sections."""

from .convention import CONSISTENT, PAPER, Convention, convention, paper_to_consistent
from .files import default_system, dumps, load, loads
from .material import EnthalpyPolynomial, Material
from .model import BOUNDARY_CONDITIONS, Beam, Damping, Patch, PiezoBeam, check_position
from .section import Layer, Section, Segment, section_at, segments

__all__ = [
    "Beam", "Patch", "Damping", "PiezoBeam", "Material", "EnthalpyPolynomial",
    "Layer", "Section", "Segment", "segments", "section_at",
    "Convention", "CONSISTENT", "PAPER", "convention", "paper_to_consistent",
    "load", "loads", "dumps", "default_system", "BOUNDARY_CONDITIONS", "check_position",
]
