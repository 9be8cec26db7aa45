"""The one numba decorator the model uses, so every kernel is compiled (and cached) the same way.

With ``NUMBA_DISABLE_JIT=1`` numba returns the plain Python functions, so the very same code runs
interpreted: that is how the compiled/interpreted ratio of ``heliman speed`` is measured.

numba's on-disk cache checks only the source file of the function it caches, so a kernel that inlines a
function from another file (integrator -> dynamics -> tire) would keep running stale code after that
file is edited. Each package that holds compiled kernels declares its folder and the folders its kernels
inline from (`guard_compiled_folder`, called when the package is imported, before anything of it
compiles): a hash of those folders' sources is compared with the one stored beside the package's caches,
and on a mismatch its cache files are removed. The model's folder is guarded here; a package of a higher
layer (heliman_env/envs, whose kernels inline the model's) guards its own, naming the model's folder as
its dependency: the dependency points down the layers, as its imports do.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

_COMPILED = os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")

MODEL_FOLDER = Path(__file__).resolve().parent
GUARDED: dict[Path, tuple[Path, ...]] = {}
"""The guarded folders and the folders each one's kernels inline from."""


def compiled_sources(folder: Path, depends_on: tuple[Path, ...] = ()) -> list[Path]:
    """The source files a folder's kernels are compiled from: every module of it and of its dependencies (not
    a list of modules: a kernel inlines functions of other modules, and a module left off a list would keep
    its stale kernels)."""
    return [p for f in (folder, *depends_on) for p in sorted(f.glob("*.py"))]


def guard_compiled_folder(folder: Path, depends_on: tuple[Path, ...] = ()) -> None:
    """Remove `folder`'s numba cache files if its sources or its dependencies' changed since they were made
    (see the module docstring); a no-op with the JIT disabled."""
    folder = Path(folder).resolve()
    GUARDED[folder] = tuple(Path(d).resolve() for d in depends_on)
    if not _COMPILED:
        return
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in compiled_sources(folder, GUARDED[folder])))
    stamp_text = digest.hexdigest()[:16]
    cache = folder / "__pycache__"
    stamp = cache / "numba-sources.sha"
    try:
        if stamp.read_text() == stamp_text:
            return
    except OSError:
        pass
    for old in (*cache.glob("*.nbi"), *cache.glob("*.nbc")):
        try:
            old.unlink()
        except OSError:
            pass  # another process removed it, or a read-only install: numba then recompiles
    try:
        cache.mkdir(exist_ok=True)
        stamp.write_text(stamp_text)
    except OSError:
        pass


guard_compiled_folder(MODEL_FOLDER)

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
