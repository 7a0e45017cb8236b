"""How a result was made: the run (profile, overrides, git revision, times) and the machine
(package versions, CPU, thread settings), recorded as flat ``run.*`` / ``env.*`` keys of every
``metrics.json``.

``experiments.compare`` reads them back: a run whose profile is not ``full`` or that has
overrides is refused for ``results/summary.md``, and a version change between two runs is the
first line of a diff.
"""

from __future__ import annotations

import os
import platform
import subprocess
import time
from importlib import metadata
from pathlib import Path

__all__ = ["PACKAGES", "THREAD_VARIABLES", "environment_record", "git_state", "is_provenance",
           "run_record"]

#: Distributions whose versions change numbers (``env.<name>``).
PACKAGES = ("numpy", "scipy", "cvxpy", "clarabel", "scs", "casadi", "pin", "pybullet",
            "pycddlib-standalone", "hydra-core", "pandas")
#: Environment variables that set thread counts (``env.threads.<name>``, ``unset`` if so).
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "RAYON_NUM_THREADS", "OPENBLAS_CORETYPE")
_PREFIXES = ("run.", "env.")


def is_provenance(key: str) -> bool:
    """Whether a metric key records provenance (``run.*``, ``env.*``), not a result."""
    return key.startswith(_PREFIXES)


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "missing"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def environment_record() -> dict[str, str | int]:
    """``env.python``, ``env.<package>`` versions, ``env.cpu``, ``env.cores``,
    ``env.threads.<variable>``."""
    out: dict[str, str | int] = {"env.python": platform.python_version(),
                                 "env.platform": platform.platform(),
                                 "env.cpu": _cpu_model(), "env.cores": os.cpu_count() or 0}
    out.update({f"env.{name}": _version(name) for name in PACKAGES})
    out.update({f"env.threads.{v}": os.environ.get(v, "unset") for v in THREAD_VARIABLES})
    return out


def git_state(root: Path | None = None) -> tuple[str, bool]:
    """``(revision, dirty)`` of the checkout holding this package (``unknown`` outside git).
    Untracked files, ``results/`` and ``dvc.lock`` (which ``dvc repro`` rewrites after each
    stage, so every stage but the first would otherwise read dirty) do not count as dirty."""
    root = root or Path(__file__).resolve().parents[1]

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                              check=True, timeout=30).stdout.strip()

    try:
        rev = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no", "--", ".",
                         ":(exclude)results", ":(exclude)dvc.lock"))
    except (OSError, subprocess.SubprocessError):
        return "unknown", False
    return rev, dirty


def run_record(profile: str, overrides: list[str], started: float) -> dict[str, object]:
    """``run.profile``, ``run.overrides`` (a list of strings), ``run.git_rev``,
    ``run.git_dirty``, ``run.started`` (UTC, ISO 8601), ``run.duration_s``."""
    rev, dirty = git_state()
    return {"run.profile": profile, "run.overrides": list(overrides), "run.git_rev": rev,
            "run.git_dirty": dirty,
            "run.started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
            "run.duration_s": round(time.time() - started, 3)}
