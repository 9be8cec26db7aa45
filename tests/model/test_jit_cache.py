"""The numba cache's staleness check covers every module that holds a compiled kernel (heliman_env/model/
_jit.py): numba itself checks only the file of the function it caches, so a kernel that inlines a function
from a module outside the hash keeps running the old code after that module is edited."""

from __future__ import annotations

from heliman_env.model import _jit
from tests import ROOT


def test_every_module_with_a_kernel_is_hashed():
    with_kernels = {p.resolve() for p in (ROOT / "heliman_env").rglob("*.py")
                    if "@jit" in p.read_text(encoding="utf-8") and p.name != "_jit.py"}
    assert with_kernels, "no kernels found"
    assert with_kernels <= {p.resolve() for p in _jit._compiled_sources()}
