"""The distribution's own namespace for the repository's top-level folders agents/ and baselines/:
installed (the wheel), they are the packages `heliman_gym.agents` and `heliman_gym.baselines`, so that the
distribution adds no top-level `agents` or `baselines` package that another distribution could clash with.
Their entry points (controllers, `heliman train`) name these modules.

In a source checkout the folders stay where they are: `heliman_gym.agents` is the folder agents/ beside
this package (`_CheckoutFinder`), and the old import paths `import agents`, `from baselines.pid import ...`
(train.py, the tests, benchmarks/, with the repository root on sys.path) are aliases of the same modules:
`agents/__init__.py`, imported under its top-level name, hands over to `alias("agents")`, which puts
`heliman_gym.agents` in its place and resolves every `agents.X` to the module `heliman_gym.agents.X`
itself. One copy of each module is loaded, so classes are the same under either name (isinstance holds
across them). `python -m agents.X` runs as before.

Standard library only: nothing here imports the project.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

PACKAGES = ("agents", "baselines")
"""The repository's folders that this namespace holds."""
_HERE = Path(__file__).resolve().parent
_ROOT = _HERE.parent


class _CheckoutFinder(importlib.abc.MetaPathFinder):
    """`heliman_gym.agents` and `heliman_gym.baselines` as the repository's folders agents/ and baselines/
    (a source checkout: the wheel has them inside this package)."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        prefix, _, name = fullname.partition(".")
        if prefix != __name__ or name not in PACKAGES:
            return None
        init = _ROOT / name / "__init__.py"
        if not init.is_file():
            return None
        return importlib.util.spec_from_file_location(fullname, init, submodule_search_locations=[str(init.parent)])


class _AliasLoader(importlib.machinery.SourceFileLoader):
    """Loads `OLD.X` as the module `heliman_gym.OLD.X` itself; `get_code` (from the file) serves runpy, so
    that `python -m OLD.X` runs the module as a script as before."""

    def __init__(self, fullname: str, target: str, path: str) -> None:
        super().__init__(fullname, path)
        self.target = target

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        module = importlib.import_module(self.target)
        self.real_spec = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        # importlib has set the alias's spec on the module: it gets its own back (relative imports read it)
        module.__spec__ = self.real_spec


class _AliasFinder(importlib.abc.MetaPathFinder):
    """Resolves `OLD.X` (OLD one of PACKAGES) to `heliman_gym.OLD.X`."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        old, dot, _ = fullname.partition(".")
        if not dot or old not in PACKAGES or sys.modules.get(old) is not sys.modules.get(f"{__name__}.{old}"):
            return None
        new = f"{__name__}.{fullname}"
        spec = importlib.util.find_spec(new)
        if spec is None or spec.origin is None:
            return None
        return importlib.util.spec_from_loader(fullname, _AliasLoader(fullname, new, spec.origin), origin=spec.origin,
                                               is_package=spec.submodule_search_locations is not None)


def alias(old: str) -> None:
    """Make the top-level name `old` (one of PACKAGES) the package heliman_gym.OLD, its submodules included
    (called by agents/__init__.py and baselines/__init__.py when imported under their old names)."""
    if old not in PACKAGES:
        raise ValueError(f"{old!r}: not one of {PACKAGES}")
    if not any(isinstance(f, _AliasFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _AliasFinder())
    sys.modules[old] = importlib.import_module(f"{__name__}.{old}")


if not (_HERE / "agents").is_dir() and not any(isinstance(f, _CheckoutFinder) for f in sys.meta_path):
    sys.meta_path.insert(0, _CheckoutFinder())
