"""The one numba decorator the model uses, so every kernel is compiled (and cached) the same way.

With ``NUMBA_DISABLE_JIT=1`` numba returns the plain Python functions, so the very same code runs
interpreted: that is how the compiled/interpreted ratio of ``heliman speed`` is measured.

numba's on-disk cache checks only the source file of the function it caches, so a kernel that inlines a
function from another file (integrator -> dynamics -> tire) would keep running stale code after that
file is edited. On import, a hash of every compiled source file of the package is compared with the one
stored beside the caches; on a mismatch the package's cache files are removed before anything compiles.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

_PACKAGE = Path(__file__).resolve().parent.parent
# The folders whose modules hold @jit kernels or constants compiled into them. Every module of a folder is
# hashed, not a list of them: a task module's kernel inlines functions of other task modules (Stow's
# potential calls Straighten's alignment), and a module left off a list would keep its stale kernels.
_COMPILED_FOLDERS = ("model", "envs")


def _compiled_sources() -> list[Path]:
    return [p for folder in _COMPILED_FOLDERS for p in sorted((_PACKAGE / folder).glob("*.py"))]


def _invalidate_stale_caches() -> None:
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in _compiled_sources())).hexdigest()[:16]
    for folder in _COMPILED_FOLDERS:
        cache = _PACKAGE / folder / "__pycache__"
        stamp = cache / "numba-sources.sha"
        try:
            if stamp.read_text() == digest:
                continue
        except OSError:
            pass
        for old in (*cache.glob("*.nbi"), *cache.glob("*.nbc")):
            try:
                old.unlink()
            except OSError:
                pass  # another process removed it, or a read-only install: numba then recompiles
        try:
            cache.mkdir(exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass


_COMPILED = os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")
if _COMPILED:
    _invalidate_stale_caches()

jit = njit(cache=True, fastmath=False, error_model="numpy")
"""Scalar kernels: compiled, cached on disk, NumPy error model (no Python exceptions on x/0)."""


@intrinsic
def _borrowed(typingctx, array):
    """A view of `array` that carries no reference count (a NULL meminfo, as numba's carray views have).

    numba counts references to every array view atomically: each slice, row and array argument of a
    compiled call adds an atomic increment and decrement, which cannot be pruned across calls that may
    raise. In the plant's step those were about a quarter of the run time. A batch kernel takes borrowed
    views of the arrays its caller passed: the caller keeps them alive for the whole call, and nothing the
    kernel does keeps a view after it returns."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        source = make_array(aryty)(context, builder, value=args[0])
        view = make_array(aryty)(context, builder)
        populate_array(view, data=source.data, shape=source.shape, strides=source.strides,
                       itemsize=source.itemsize, meminfo=cgutils.get_null_value(source.meminfo.type))
        return view._getvalue()

    return array(array), codegen


def _same_array(array):
    """Interpreted (NUMBA_DISABLE_JIT=1): no reference counts to skip, the array itself."""
    return array


borrowed = _borrowed if _COMPILED else _same_array
