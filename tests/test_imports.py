"""The import graph: no cycles in cwslib, no upward arrows, plots without a solver stack.

Read with :mod:`ast` (nothing is imported): every ``import`` / ``from ... import`` statement,
at module level or inside a function; one under ``if TYPE_CHECKING:`` counts too (it never
runs, but it is an arrow of the design: a cycle through it is a cycle).
``from a.b import c`` is an edge to ``a.b.c`` when that is a module, else to
``a.b``; relative imports are resolved against the importing module.

* cwslib has no import cycle (a strongly connected component of more than one module, or a
  module importing itself);
* no cwslib module imports ``experiments``, ``hydra`` or ``pandas`` (the library has no I/O
  and no Hydra);
* what an ``experiments/plots`` module loads (its own imports and, transitively, the
  module-level imports of the project modules they load, with each package's
  ``__init__``) holds no ``cvxpy``, ``clarabel`` or ``casadi``: figures are drawn from
  tables;
* no pipeline module (``experiments/<p>.py`` with a ``conf/<p>`` folder) imports another.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROJECT = ("cwslib", "experiments")
FORBIDDEN_IN_LIBRARY = ("experiments", "hydra", "pandas")
SOLVER_STACK = ("cvxpy", "clarabel", "casadi")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(package: str) -> dict[str, Path]:
    return {_module_name(p): p for p in sorted((ROOT / package).rglob("*.py"))}


MODULES = {name: path for pkg in PROJECT for name, path in _modules(pkg).items()}


def _is_type_checking(node: ast.AST) -> bool:
    if not isinstance(node, ast.If):
        return False
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _walk(node: ast.AST, top: bool) -> Iterator[tuple[ast.AST, bool]]:
    """Import statements below ``node`` with whether they run at import time (not those in
    a function or under ``if TYPE_CHECKING:``)."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.Import, ast.ImportFrom)):
            yield child, top
        inner = top and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                               ast.Lambda)) and not _is_type_checking(child)
        yield from _walk(child, inner)


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    is_pkg = MODULES[module].name == "__init__.py"
    base = module.split(".")
    base = base if is_pkg else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def imports(module: str) -> list[tuple[str, bool]]:
    """``(imported module, at import time)`` of every import statement of ``module``."""
    return list(_imports(MODULES[module], module))


@cache
def _imports(path: Path, module: str) -> tuple[tuple[str, bool], ...]:
    tree = ast.parse(path.read_text(), str(path))
    out = []
    for node, top in _walk(tree, True):
        if isinstance(node, ast.Import):
            out += [(a.name, top) for a in node.names]
            continue
        target = _resolve(module, node)
        for a in node.names:
            sub = f"{target}.{a.name}"
            out.append((sub if sub in MODULES else target, top))
    return tuple(out)


def _graph(package: str) -> dict[str, set[str]]:
    """Edges between the modules of ``package`` (module- and function-level imports)."""
    inside = _modules(package)
    return {m: {t for t, _ in imports(m) if t in inside and t != m} | (
        {m} if any(t == m for t, _ in imports(m)) else set()) for m in inside}


def import_cycles(package: str = "cwslib") -> list[list[str]]:
    """Strongly connected components of more than one module (and self-imports)."""
    graph = _graph(package)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
            if len(comp) > 1 or v in graph[v]:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _top(name: str) -> str:
    return name.split(".")[0]


def loaded(module: str) -> set[str]:
    """Modules importing ``module`` loads: its own imports (function-level too) and the
    import-time imports of every project module reached, with their packages' ``__init__``."""
    seen: set[str] = set()
    todo = [t for t, _ in imports(module)]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        parts = m.split(".")
        todo += [".".join(parts[:k]) for k in range(1, len(parts))]
        if m in MODULES:
            todo += [t for t, top in imports(m) if top]
    return seen


def pipeline_modules() -> list[str]:
    """``experiments.<p>`` for every pipeline ``p`` (a Hydra app with ``conf/<p>``)."""
    return sorted(f"experiments.{d.name}" for d in (ROOT / "conf").iterdir()
                  if d.is_dir() and f"experiments.{d.name}" in MODULES)


def test_the_library_has_no_import_cycle():
    cycles = import_cycles("cwslib")
    assert not cycles, "import cycles in cwslib:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def test_the_library_imports_neither_experiments_nor_hydra_nor_pandas():
    bad = [f"{m} imports {t}" for m in sorted(_modules("cwslib")) for t, _ in imports(m)
           if _top(t) in FORBIDDEN_IN_LIBRARY]
    assert not bad, "\n".join(bad)


PLOTS = sorted(m for m in MODULES if m.startswith("experiments.plots."))


@pytest.mark.parametrize("module", PLOTS)
def test_a_plot_loads_no_solver_stack(module):
    stack = sorted({m for m in loaded(module) if _top(m) in SOLVER_STACK})
    assert not stack, f"{module} loads {stack}"


def test_no_pipeline_imports_another():
    pipes = pipeline_modules()
    assert "experiments.grasp" in pipes and "experiments.grasp_scaling" in pipes
    bad = [f"{m} imports {t}" for m in pipes for t, _ in imports(m)
           if t in pipes and t != m]
    assert not bad, "\n".join(bad)


def test_the_graph_sees_function_level_imports_and_cycles(tmp_path, monkeypatch):
    """The walker itself: function-level and TYPE_CHECKING imports are edges."""
    pkg = tmp_path / "cwslib"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from cwslib import b\n")
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                              "    from cwslib import c\nfrom . import a\n")
    (pkg / "c.py").write_text("import cwslib.b\n")
    (pkg / "d.py").write_text("def g():\n    import cwslib.d\n")
    this = sys.modules[__name__]
    monkeypatch.setattr(this, "ROOT", tmp_path)
    monkeypatch.setattr(this, "MODULES", _modules("cwslib"))
    assert import_cycles("cwslib") == [["cwslib.a", "cwslib.b", "cwslib.c"], ["cwslib.d"]]
