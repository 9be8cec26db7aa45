"""The import graph of the project (from the source's AST, imports inside functions and under
`if TYPE_CHECKING:` included) has no circle and no import from a lower layer to a higher one, the layers
being the table of docs/architecture.md, where every module must be placed (no row catches modules it does
not name). Dependencies by path (a compiled package's numba cache guard, heliman_env/model/_jit.py) point
down the layers too. Also: no file cites a document outside the repository."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

from tests import ROOT

PACKAGES = ("heliman_env", "heliman_gym", "baselines", "agents", "benchmarks", "docs", "examples")
TOP_MODULES = ("train",)


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for the project's own source (tests excluded)."""
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    for name in TOP_MODULES:
        out[name] = ROOT / f"{name}.py"
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    """ids of the import nodes inside `if TYPE_CHECKING:` blocks (annotations only, not run)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            out |= {id(n) for b in node.body for n in ast.walk(b)}
    return out


def _imports(name: str, path: Path, known: set[str], type_checking: bool = True) -> set[str]:
    """The project modules that module `name` imports (the longest known prefix of each imported name);
    without `type_checking`, the imports of `if TYPE_CHECKING:` blocks are left out."""
    is_package = path.name == "__init__.py"
    package = name if is_package else name.rpartition(".")[0]
    found: set[str] = set()

    def resolve(target: str) -> None:
        while target and target not in known:
            target = target.rpartition(".")[0]
        if target and target != name:
            found.add(target)

    def resolve_from(module: str, names: list[str]) -> None:
        """`from module import a, b`: the submodules a, b where they are modules, else module itself."""
        attributes = False
        for n in names:
            if f"{module}.{n}" in known:
                resolve(f"{module}.{n}")
            else:
                attributes = True
        if attributes:
            resolve(module)

    tree = ast.parse(path.read_text(), str(path))
    skip = set() if type_checking else _type_checking_nodes(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                resolve(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                prefix = ".".join(base)
                module = f"{prefix}.{node.module}" if node.module else prefix
            else:
                module = node.module or ""
            resolve_from(module, [alias.name for alias in node.names])
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module":
            arg = node.args[0] if node.args else None
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                resolve(arg.value)
    return found


def _graph(type_checking: bool = True) -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {name: _imports(name, path, known, type_checking) for name, path in mods.items()}


def _layers() -> list[tuple[int, str]]:
    """(layer, module prefix) rows of the table in docs/architecture.md."""
    rows = []
    for line in (ROOT / "docs" / "architecture.md").read_text().splitlines():
        m = re.match(r"\|\s*(\d+)\s*\|(.*?)\|", line)
        if m:
            for prefix in re.findall(r"`([\w.]+)`", m.group(2)):
                rows.append((int(m.group(1)), prefix))
    return rows


def _layer(module: str, rows: list[tuple[int, str]]) -> int:
    """The layer of the row whose name is the module's longest prefix. A name that other rows extend (the
    top package `heliman_env`, whose subpackages have rows of their own) places only itself: a new module
    must be placed, not caught."""
    extended = {p for _, p in rows if any(q.startswith(p + ".") for _, q in rows)}
    best = None
    for layer, prefix in rows:
        if module == prefix or (module.startswith(prefix + ".") and prefix not in extended):
            if best is None or len(prefix) > len(best[1]):
                best = (layer, prefix)
    if best is None:
        raise AssertionError(f"module {module} is in no layer of docs/architecture.md")
    return best[0]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_has_no_circle():
    """Annotation imports (`if TYPE_CHECKING:`) count: a circle through them is a circle of the design."""
    graph = _graph(type_checking=True)
    assert "heliman_env.envs.task" in graph["heliman_env.envs.core"]  # the graph was read
    assert _cycles(graph) == []


def test_no_import_reaches_a_higher_layer():
    rows = _layers()
    assert len({layer for layer, _ in rows}) >= 8, "the layer table of docs/architecture.md was not read"
    graph = _graph()
    upward = [f"{a} (layer {_layer(a, rows)}) imports {b} (layer {_layer(b, rows)})"
              for a, targets in graph.items() for b in sorted(targets) if _layer(b, rows) > _layer(a, rows)]
    assert upward == []


def test_the_checks_catch_a_circle_and_an_upward_import():
    """The two checks above can fail: a made-up graph with a circle and an upward edge."""
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    rows = [(1, "low"), (2, "high"), (3, "top"), (1, "top.base")]
    assert _layer("low.x", rows) == 1 and _layer("high", rows) == 2 and _layer("top.base.y", rows) == 1
    assert _layer("top", rows) == 3
    for module in ("elsewhere", "top.new"):  # the top package's row does not catch a new module
        with pytest.raises(AssertionError, match="no layer"):
            _layer(module, rows)
    tree = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import b\n")
    assert len(_type_checking_nodes(tree)) == 2  # the annotation import is seen (and counted by the graph)


def test_path_dependencies_point_down():
    """A compiled package's cache guard hashes the folders its kernels inline from: never a higher layer's."""
    import heliman_env  # noqa: F401  (the packages guard their folders on import)
    from heliman_env.model import _jit

    rows = _layers()

    def layer_of(folder: Path) -> int:
        return _layer(".".join(folder.relative_to(ROOT).parts), rows)

    assert len(_jit.GUARDED) >= 2
    for folder, depends in _jit.GUARDED.items():
        if ROOT in folder.parents:
            assert all(layer_of(d) <= layer_of(folder) for d in depends), (folder, depends)


def test_nothing_outside_the_model_reads_the_plant_layout():
    """Only heliman_env/model uses the storage layout (layout.py); the rest reads the readout and the
    plant's named properties."""
    graph = _graph()
    users = sorted(m for m, targets in graph.items() if "heliman_env.model.layout" in targets
                   and not m.startswith("heliman_env.model"))
    assert users == []


def test_no_file_cites_a_document_outside_the_repository():
    patterns = ["-e", "DESIGN\\.md", "-e", "\\.\\./shared"]
    out = subprocess.run(["git", "grep", "-lI", *patterns, "--", ":!tests/test_architecture.py"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.stdout.split() == []


MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 120


def _compiled(node: ast.FunctionDef) -> bool:
    """A numba kernel (njit or jit decorator): its length is the physics it compiles, not structure."""
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def test_no_source_file_or_function_is_too_long_to_read():
    """Split by job: no source file over 600 lines, no function over 120 lines outside the compiled kernels."""
    long_files, long_functions = [], []
    for package in ("heliman_env", "heliman_gym", "agents", "baselines"):
        for path in sorted((ROOT / package).rglob("*.py")):
            text = path.read_text()
            rel = path.relative_to(ROOT)
            if text.count("\n") > MAX_FILE_LINES:
                long_files.append(f"{rel}: {text.count(chr(10))} lines")
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not _compiled(node):
                    length = node.end_lineno - node.lineno + 1
                    if length > MAX_FUNCTION_LINES:
                        long_functions.append(f"{rel}:{node.lineno} {node.name}: {length} lines")
    assert not long_files and not long_functions, long_files + long_functions
