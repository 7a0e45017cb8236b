"""Time every dvc stage's full profile and print it against its budget (issue 27).

``python benchmarks/pipelines.py [--stages cws walking ...] [--scratch DIR] [--dry-run]``

Each stage's command is read from ``dvc.yaml`` and run as written, except that its output goes
to ``--scratch`` (``out_dir=<scratch>/<stage>``), so the committed ``results/`` are never
touched (the ``compare`` stage, which only reads them, is left out). The table gives the wall
time of each stage, its budget, and the sum; the load average before and after each stage is
printed beside it, because a loaded machine makes every number an upper bound. Nothing is
asserted: this is a measurement (run it on an idle machine).
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

#: Seconds per stage: issue 27's budgets (cws, walking and posture "as today or faster": the
#: stage times of the fresh-clone run it measured; grasp_arm: issue 24's 5 minutes;
#: grasp_seeds, the per-seed runs of issue 20 written after issue 27: the grasp stage's 5 minutes).
BUDGET_S: dict[str, float] = {
    "cws": 270.0,
    "walking": 30.0,
    "grasp_scaling": 300.0,
    "grasp_seeds": 300.0,
    "grasp": 300.0,
    "posture": 240.0,
    "grasp_reachability": 480.0,
    "grasp_arm": 300.0,
    "walls": 120.0,
    "lyapunov": 180.0,
}
TOTAL_BUDGET_S = 1800.0  # README command 1, install included


def stage_commands(stage: dict, scratch: Path, name: str) -> list[str]:
    """The stage's commands with their output redirected to ``scratch/name``."""
    cmds = stage["cmd"] if isinstance(stage["cmd"], list) else [stage["cmd"]]
    out = scratch / name
    fixed = []
    for cmd in cmds:
        cmd = re.sub(r"out_dir=\S+", "", cmd).strip()
        fixed.append(f"{cmd} out_dir={shlex.quote(str(out))}")
    return fixed


def run_stage(cmds: list[str], log: Path) -> tuple[float, int]:
    """Wall time and exit code of the commands run in order (stop at the first failure)."""
    t0 = time.perf_counter()
    rc = 0
    with log.open("w") as fh:
        for cmd in cmds:
            rc = subprocess.run(cmd, shell=True, cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT,
                                check=False).returncode
            if rc:
                break
    return time.perf_counter() - t0, rc


def main() -> int:
    stages = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]
    names = [n for n in stages if n in BUDGET_S]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stages", nargs="*", default=names, choices=names)
    ap.add_argument("--scratch", type=Path, default=None, help="output folder (a temp dir)")
    ap.add_argument("--dry-run", action="store_true", help="print the commands only")
    args = ap.parse_args()
    scratch = args.scratch or Path(tempfile.mkdtemp(prefix="cws-pipelines-"))
    scratch.mkdir(parents=True, exist_ok=True)
    print(f"# pipelines — {os.cpu_count()} cores, python {sys.version.split()[0]}, "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, outputs in {scratch}\n")
    rows, total = [], 0.0
    for name in args.stages:
        cmds = stage_commands(stages[name], scratch, name)
        if args.dry_run:
            print("\n".join(cmds))
            continue
        load0 = os.getloadavg()[0]
        seconds, rc = run_stage(cmds, scratch / f"{name}.log")
        total += seconds
        budget = BUDGET_S[name]
        rows.append((name, seconds, budget, rc, load0, os.getloadavg()[0]))
        print(f"{name}: {seconds:.0f} s (budget {budget:.0f} s), exit {rc}", flush=True)
    if args.dry_run:
        return 0
    print("\n| stage | time (s) | budget (s) | within | exit | load before / after |")
    print("|---|---|---|---|---|---|")
    for name, seconds, budget, rc, l0, l1 in rows:
        ok = "yes" if seconds <= budget and rc == 0 else "no"
        print(f"| {name} | {seconds:.0f} | {budget:.0f} | {ok} | {rc} | {l0:.1f} / {l1:.1f} |")
    budget_sum = sum(BUDGET_S[n] for n, *_ in rows)
    print(f"| **sum** | {total:.0f} | {budget_sum:.0f} | {'yes' if total <= budget_sum else 'no'}"
          " | | |")
    print(f"\nREADME command 1 budget, install included: {TOTAL_BUDGET_S:.0f} s")
    return max((r[3] for r in rows), default=0)


if __name__ == "__main__":
    sys.exit(main())
