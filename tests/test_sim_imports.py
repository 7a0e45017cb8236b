"""cwslib.sim is the physics check only: it imports neither the planner nor the solvers."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

SIM = Path(__file__).resolve().parents[1] / "cwslib" / "sim"
HEAVY = ("casadi", "cvxpy", "cdd", "cwslib.posture", "cwslib.grasp", "cwslib.planning")


def test_import_sim_loads_no_solver_nor_planner() -> None:
    code = (
        "import json, sys; import cwslib.sim; "
        f"loaded = [m for m in {list(HEAVY)!r} if m in sys.modules]; "
        "print(json.dumps([cwslib.sim.__file__, loaded]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True,
        cwd=SIM.parents[1],
    )
    where, loaded = json.loads(out.stdout.strip().splitlines()[-1])
    assert Path(where).parent == SIM  # this checkout's package
    assert loaded == []


def _imported_modules(path: Path) -> set[str]:
    mods: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            mods |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module is not None:
            mods.add(node.module)
    return mods


@pytest.mark.parametrize("path", sorted(SIM.glob("*.py")), ids=lambda p: p.name)
def test_no_sim_module_imports_the_planner(path: Path) -> None:
    """Not even lazily, inside a function."""
    bad = {m for m in _imported_modules(path) if m.split(".")[0] in ("casadi", "cvxpy", "cdd")
           or m.startswith(("cwslib.posture", "cwslib.grasp", "cwslib.planning"))}
    assert not bad, f"{path.name} imports {sorted(bad)}"
