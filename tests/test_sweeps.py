"""The cluster path: a Hydra multirun through ``hydra/launcher=submitit_local`` (jobs pickled
and run in separate processes, as submitit does on SLURM) gives the same collected table as the
joblib launcher used here."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _shards(tmp: Path, launcher: str) -> pd.DataFrame:
    shards = tmp / f"shards_{launcher}"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.grasp_reachability", "--multirun", "profile=quick",
         f"hydra/launcher={launcher}", f"shards_dir={shards}",
         f"hydra.sweep.dir={tmp / ('sweep_' + launcher)}"],
        cwd=tmp, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
        timeout=1500)
    assert proc.returncode == 0, proc.stderr[-3000:]
    files = sorted(shards.glob("shard_*.json"))
    assert [f.name for f in files] == ["shard_000.json", "shard_001.json"]
    rows = [row for f in files for row in json.loads(f.read_text())["rows"]]
    return pd.DataFrame(rows).sort_values("target").reset_index(drop=True)


@pytest.mark.slow
def test_submitit_local_sweep_equals_the_joblib_sweep(tmp_path: Path):
    joblib = _shards(tmp_path, "joblib")
    submitit = _shards(tmp_path, "submitit_local")
    assert len(joblib) == 40  # the quick profile's targets, in two shards
    timing = [c for c in joblib.columns if c.endswith("time_s")]
    pd.testing.assert_frame_equal(joblib.drop(columns=timing), submitit.drop(columns=timing))
    assert (submitit["status"] != "").all()
