"""dvc.yaml cannot go stale: each stage's ``deps`` cover the import closure of its command.

For every ``python -m <module>`` of a stage, a fresh interpreter imports the module, then every
module of this repository that any loaded repository file names in an ``import`` statement
(function-level imports included, e.g. the figures imported at the end of a run), until nothing
new appears; the repository files in ``sys.modules`` must all lie under one of the stage's
``deps`` (a folder covers every file below it).
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path, PurePosixPath

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
STAGES = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]

#: Run in a fresh interpreter: argv[1] is the module; prints the closure (repo-relative paths).
CLOSURE_SCRIPT = r"""
import ast, importlib, importlib.util, json, sys
from pathlib import Path

root = Path.cwd().resolve()


def in_repo(path):
    if not path:
        return False
    try:
        rel = Path(path).resolve().relative_to(root)
    except (TypeError, ValueError):
        return False
    # an environment inside the checkout (.venv, as the README creates it) is not the repo's
    return rel.suffix == ".py" and not ({"site-packages", "dist-packages"} & set(rel.parts)
                                        or rel.parts[0].startswith("."))


def repo_modules():
    return {Path(m.__file__).resolve(): m for m in list(sys.modules.values())
            if in_repo(getattr(m, "__file__", None))}


def named_modules(path, package):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)\
                if node.level else node.module
            yield base
            yield from (f"{base}.{a.name}" for a in node.names)


def ours(name):
    try:
        spec = importlib.util.find_spec(name.split(".")[0])
    except (ImportError, ValueError):
        return False
    return spec is not None and any(in_repo(p) for p in
                                    [spec.origin, *(spec.submodule_search_locations or [])])


importlib.import_module(sys.argv[1])
seen = set()
while True:
    loaded = repo_modules()
    new = set(loaded) - seen
    if not new:
        break
    seen |= new
    for path in new:
        module = loaded[path]
        package = module.__name__ if path.name == "__init__.py" else module.__package__
        for name in named_modules(path, package):
            if ours(name):
                try:
                    importlib.import_module(name)
                except ImportError:  # ``from package import attribute``
                    pass
print(json.dumps(sorted(str(p.relative_to(root).as_posix()) for p in seen)))
"""


def stage_modules(stage: dict) -> list[str]:
    """The modules a stage runs with ``python -m`` (``cmd`` is a string or a list)."""
    cmds = stage["cmd"] if isinstance(stage["cmd"], list) else [stage["cmd"]]
    out = []
    for cmd in cmds:
        argv = shlex.split(cmd)
        out += [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "-m"]
    return out


def import_closure(module: str) -> set[str]:
    """Repository files (relative, posix) loaded by importing ``module`` and every repository
    module its files import (see the module docstring)."""
    proc = subprocess.run([sys.executable, "-c", CLOSURE_SCRIPT, module], cwd=ROOT,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return set(json.loads(proc.stdout.strip().splitlines()[-1]))


def uncovered(files: set[str], deps: list[str]) -> set[str]:
    """The ``files`` that no dependency path covers (a dependency covers itself and, as a
    folder, every file below it)."""
    roots = [PurePosixPath(d.rstrip("/")) for d in deps]
    return {f for f in files
            if not any(PurePosixPath(f) == r or r in PurePosixPath(f).parents for r in roots)}


def test_coverage_function_finds_a_missing_dep():
    """A synthetic stage that misses one module is reported; folders cover their files."""
    closure = {"cwslib/__init__.py", "cwslib/grasp/bmi.py", "experiments/__init__.py",
               "experiments/app.py", "experiments/cws.py"}
    deps = ["cwslib", "experiments/__init__.py", "experiments/cws.py", "results/cws"]
    assert uncovered(closure, deps) == {"experiments/app.py"}
    assert uncovered(closure, [*deps, "experiments/app.py"]) == set()
    assert uncovered(closure, ["cwslib/grasp", "experiments/"]) == {"cwslib/__init__.py"}
    assert uncovered({"cwslib_extra/x.py"}, ["cwslib"]) == {"cwslib_extra/x.py"}
    assert stage_modules({"cmd": ["python -m experiments.a +x=1", "python -m experiments.b"]}) \
        == ["experiments.a", "experiments.b"]


def test_closure_includes_function_level_imports():
    """``experiments.cws`` imports its figures module only inside ``run``."""
    closure = import_closure("experiments.cws")
    assert {"experiments/plots/cws.py", "experiments/app.py", "cwslib/__init__.py"} <= closure
    assert not any(f.startswith("tests/") for f in closure)


@pytest.mark.parametrize("name", sorted(STAGES))
def test_stage_deps_cover_the_import_closure(name: str):
    stage = STAGES[name]
    modules = stage_modules(stage)
    assert modules, f"stage {name} runs no python -m module"
    for module in dict.fromkeys(modules):
        missing = uncovered(import_closure(module), stage.get("deps", []))
        assert not missing, f"dvc.yaml stage {name}: add to deps {sorted(missing)}"
