"""Gymnasium environments: one module per task family (straighten, traverse, stow)."""

from .stow import StowEnv, StowVectorEnv
from .straighten import StraightenEnv, StraightenVectorEnv
from .traverse import TraverseEnv, TraverseVectorEnv

__all__ = ["StowEnv", "StowVectorEnv", "StraightenEnv", "StraightenVectorEnv", "TraverseEnv", "TraverseVectorEnv"]
