"""The one numba decorator the model uses, so every kernel is compiled (and cached) the same way.

With ``NUMBA_DISABLE_JIT=1`` numba returns the plain Python functions, so the very same code runs
interpreted: that is how the compiled/interpreted ratio of ``heliman speed`` is measured.
"""

from __future__ import annotations

from numba import njit

jit = njit(cache=True, fastmath=False, error_model="numpy")
"""Scalar kernels: compiled, cached on disk, NumPy error model (no Python exceptions on x/0)."""
