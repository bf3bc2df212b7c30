"""Reduced-order (Ritz) models, section 4.2."""

from .assemble import BASES, Quadrature, reduced_model
from .model import ReducedModel

__all__ = ["ReducedModel", "reduced_model", "BASES", "Quadrature"]
