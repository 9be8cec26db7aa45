"""The numba helpers of heliman_env/model/_jit.py. The cache's staleness check covers every module that
holds a compiled kernel: numba itself checks only the file of the function it caches, so a kernel that
inlines a function from a module outside the hash keeps running the old code after that module is edited.
A borrowed view (the batch kernels' arrays without reference counting) is the caller's array."""

from __future__ import annotations

import numpy as np
from numba import njit

from heliman_env.model import _jit
from tests import ROOT


def test_every_module_with_a_kernel_is_in_a_guarded_folder_and_dependencies_point_down():
    import heliman_env.envs  # noqa: F401  (guards its folder on import)

    with_kernels = {p.resolve() for p in (ROOT / "heliman_env").rglob("*.py")
                    if "@jit" in p.read_text(encoding="utf-8") and p.name != "_jit.py"}
    assert with_kernels, "no kernels found"
    guarded = {p.resolve() for folder in _jit.GUARDED for p in _jit.compiled_sources(folder)}
    assert with_kernels <= guarded
    # the task kernels inline the model's functions: the envs folder's hash covers the model's sources
    envs = (ROOT / "heliman_env" / "envs").resolve()
    assert _jit.GUARDED[envs] == (_jit.MODEL_FOLDER,) and _jit.GUARDED[_jit.MODEL_FOLDER] == ()


def test_a_changed_dependency_removes_the_dependants_caches(tmp_path, monkeypatch):
    low, high = tmp_path / "low", tmp_path / "high"
    for folder in (low, high):
        (folder / "__pycache__").mkdir(parents=True)
        (folder / "m.py").write_text("x = 1\n")
    monkeypatch.setattr(_jit, "_COMPILED", True)
    _jit.guard_compiled_folder(high, depends_on=(low,))
    cached = high / "__pycache__" / "m.f-1.py311.nbi"
    cached.write_text("")
    _jit.guard_compiled_folder(high, depends_on=(low,))
    assert cached.exists()  # nothing changed
    (low / "m.py").write_text("x = 2\n")
    _jit.guard_compiled_folder(high, depends_on=(low,))
    assert not cached.exists()
    _jit.GUARDED.pop(high.resolve())


@njit
def _write_rows_through_borrowed(a, value):
    view = _jit.borrowed(a)
    for i in range(view.shape[0]):
        row = view[i]  # a row of a borrowed view: no reference count either
        row[1:] = value + i
    return view.shape[0], view.strides[0]


def test_a_borrowed_view_shares_the_callers_data_shape_and_strides():
    a = np.zeros((3, 4))[:, ::2]  # not contiguous: the view must keep the strides
    a_base = a.base
    n, row_stride = _write_rows_through_borrowed(a, 5.0)
    assert (n, row_stride) == (3, 32)
    assert a.tolist() == [[0.0, 5.0], [0.0, 6.0], [0.0, 7.0]]
    assert a_base[:, 1].tolist() == [0.0, 0.0, 0.0] and a_base[:, 2].tolist() == [5.0, 6.0, 7.0]
