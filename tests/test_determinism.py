"""The same command twice (two processes) gives identical metrics and tables apart from timing
fields and provenance (issues 20, 21): the quick profile of each pipeline, compared with the
session's shared run of the same profile."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from experiments.compare import is_timing
from experiments.provenance import is_provenance

#: (pipeline, overrides) exactly as the pipeline's own test module runs it (shared run).
CASES = [("cws",), ("walking",), ("grasp",), ("posture", "push.enabled=false"), ("grasp_arm",),
         ("lyapunov",), ("walls",), ("grasp_reachability",)]


def _metrics(folder: Path) -> dict:
    m = json.loads((folder / "metrics.json").read_text())
    return {k: v for k, v in m.items() if not is_timing(k) and not is_provenance(k)}


def _tables(folder: Path) -> dict[str, pd.DataFrame]:
    out = {}
    for path in sorted((folder / "tables").glob("*.csv*")):
        df = pd.read_csv(path)
        out[path.name] = df.drop(columns=[c for c in df.columns if is_timing(str(c))])
    return out


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_a_second_process_gives_the_same_results(case, quick_pipeline):
    name, *overrides = case
    first = quick_pipeline(name, *overrides)
    second = quick_pipeline(name, *overrides, fresh=True)
    assert _metrics(first) == _metrics(second)
    a, b = _tables(first), _tables(second)
    assert a.keys() == b.keys()
    for table in a:
        pd.testing.assert_frame_equal(a[table], b[table], obj=table)
