"""Reduced-order (Ritz) models, section 4.2."""

from .model import ReducedModel

__all__ = ["ReducedModel"]
