"""The claims table and the run-vs-run compare, on small synthetic results folders."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml

from experiments.claims import claims_table, judge, load_claims, verdict
from experiments.compare import build_summary, headline, main, metrics_diff, verdict_flips

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "conf" / "reference" / "thesis.yaml"

CLAIMS = [
    {"id": "a.margin", "pipeline": "a", "metric": "margin", "claim": "margin at least 70 N",
     "source": "Fig. 1", "value_source": "thesis text p. 1", "thesis": 70, "check": "ge_rel",
     "factor": 1.0, "kind": "claim"},
    {"id": "a.gap", "pipeline": "a", "metric": "gap", "claim": "gap small",
     "source": "Fig. 2", "value_source": "thesis code x.m", "thesis": 0.012, "check": "le",
     "threshold": 0.02, "kind": "claim"},
    {"id": "b.future", "pipeline": "b", "metric": "thing", "claim": "not built yet",
     "source": "Fig. 3", "value_source": "none", "thesis": 1, "check": "ge",
     "threshold": 1, "kind": "claim"},
    {"id": "a.push", "pipeline": "a", "metric": "push_ratio", "claim": "push agrees",
     "source": "this workspace", "value_source": "none", "thesis": 1, "check": "ge",
     "threshold": 1, "kind": "check"},
    {"id": "a.time", "pipeline": "a", "metric": "time_s", "claim": "solve time",
     "source": "Sec. 1", "value_source": "thesis text p. 2", "thesis": 9, "check": "le",
     "threshold": 9, "kind": "timing"},
]


def _write(folder: Path, pipeline: str, metrics: dict) -> None:
    (folder / pipeline).mkdir(parents=True, exist_ok=True)
    (folder / pipeline / "metrics.json").write_text(json.dumps(metrics))


@pytest.fixture
def reference(tmp_path: Path) -> Path:
    path = tmp_path / "thesis.yaml"
    path.write_text(yaml.safe_dump({"claims": CLAIMS}))
    return path


GOOD = {"margin": 80.0, "gap": 0.005, "push_ratio": 1.2, "time_s": 1.0}


def test_the_reference_file_is_valid_and_every_row_has_a_source():
    claims = load_claims(REFERENCE)
    assert len(claims) >= 40
    for c in claims:
        assert str(c["value_source"]).strip(), c["id"]
        assert str(c["source"]).strip(), c["id"]


def test_a_wrong_metric_flips_its_row_to_no(tmp_path: Path, reference: Path):
    _write(tmp_path / "good", "a", GOOD)
    _write(tmp_path / "bad", "a", {**GOOD, "margin": GOOD["margin"] / 2})
    good = build_summary(tmp_path / "good", reference).set_index("id")["reproduced"]
    bad = build_summary(tmp_path / "bad", reference).set_index("id")["reproduced"]
    assert good["a.margin"] == "yes" and bad["a.margin"] == "no"
    assert good["a.gap"] == bad["a.gap"] == "yes"


def test_a_missing_metric_is_not_run_never_yes(tmp_path: Path, reference: Path):
    _write(tmp_path, "a", {"gap": float("nan"), "push_ratio": "n/a"})
    table = build_summary(tmp_path, reference).set_index("id")["reproduced"]
    assert table["a.margin"] == table["a.gap"] == table["b.future"] == "not run"
    assert table["a.push"] == "not run"


def test_headline_counts_claims_only_with_not_run(tmp_path: Path, reference: Path):
    _write(tmp_path, "a", {"margin": 60.0, "gap": 0.5, "push_ratio": 0.9, "time_s": 30.0})
    table = build_summary(tmp_path, reference)
    assert headline(table) == "0 reproduced, 2 not reproduced, 1 not run, of 3 thesis claims"
    verdicts = table.set_index("id")["reproduced"]
    assert verdicts["a.push"] == "not confirmed" and verdicts["a.time"] == "slower"


def test_summary_sections_keep_timings_out_of_the_count(tmp_path: Path, reference: Path):
    _write(tmp_path, "a", GOOD)
    main(["--results", str(tmp_path), "--reference", str(reference), "--quiet"])
    md = (tmp_path / "summary.md").read_text()
    assert "2 reproduced, 0 not reproduced, 1 not run, of 3 thesis claims" in md
    claims_part, rest = md.split("## Independent checks")
    assert "a.time" not in claims_part and "a.push" not in claims_part
    assert "## Timings" in rest and "a.time" in rest.split("## Timings")[1]
    csv = pd.read_csv(tmp_path / "summary.csv")
    assert set(csv["kind"]) == {"claim", "check", "timing"}


def test_rules():
    row = {"thesis": 10.0, "threshold": 5, "tol": 0.1, "factor": 0.5, "lo": 1, "hi": 2}
    assert judge("ge_rel", 5.0, row) and not judge("ge_rel", 4.9, row)
    assert judge("le_rel", 5.0, row) and not judge("le_rel", 5.1, row)
    assert judge("rel", 10.9, row) and not judge("rel", 11.1, row)
    assert judge("between", 1.5, row) and not judge("between", 2.5, row)
    with pytest.raises(ValueError, match="unknown check"):
        judge("roughly", 1.0, row)


def test_malformed_rows_are_named(tmp_path: Path):
    path = tmp_path / "bad.yaml"
    row = {k: v for k, v in CLAIMS[0].items() if k != "value_source"}
    path.write_text(yaml.safe_dump({"claims": [row]}))
    with pytest.raises(ValueError, match="a.margin: missing value_source"):
        load_claims(path)
    path.write_text(yaml.safe_dump({"claims": [{**CLAIMS[0], "check": "ge"}]}))
    with pytest.raises(ValueError, match="a.margin: check ge needs threshold"):
        load_claims(path)


def test_run_vs_run_diff_and_flips(tmp_path: Path, reference: Path):
    old, new = tmp_path / "old", tmp_path / "new"
    _write(old, "a", {**GOOD, "label": "x", "same": 1})
    _write(new, "a", {**GOOD, "margin": 40.0, "gap": 0.004, "label": "y", "same": 1})
    claims = load_claims(reference)
    o = {"a": json.loads((old / "a/metrics.json").read_text())}
    n = {"a": json.loads((new / "a/metrics.json").read_text())}
    diff = metrics_diff(o, n).set_index("metric")
    assert set(diff.index) == {"margin", "gap", "label"}
    assert diff.loc["margin", "change"] == pytest.approx(-40.0)
    assert diff.loc["margin", "rel_change"] == pytest.approx(-0.5)
    assert pd.isna(diff.loc["label", "change"])
    flips = verdict_flips(claims, o, n)
    assert list(flips["id"]) == ["a.margin"]
    assert flips.loc[0, "reproduced_old"] == "yes" and flips.loc[0, "reproduced_new"] == "no"

    out = tmp_path / "report"
    main(["--results", str(new), "--baseline", str(old), "--reference", str(reference),
          "--out", str(out), "--quiet"])
    assert pd.read_csv(out / "flips.csv")["id"].tolist() == ["a.margin"]
    assert len(pd.read_csv(out / "diff.csv")) == 3
    assert "1 verdicts flipped" in (out / "diff.md").read_text()
    assert not (new / "summary.md").exists()  # a compare never rewrites the summary


def test_baseline_from_a_git_revision(tmp_path: Path, reference: Path):
    repo = tmp_path / "repo"
    _write(repo / "results", "a", GOOD)
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run(["git", "init", "-q"], cwd=repo, check=True)
    subprocess.run([*git, "add", "."], cwd=repo, check=True)
    subprocess.run([*git, "commit", "-qm", "run 1"], cwd=repo, check=True)
    _write(repo / "results", "a", {**GOOD, "gap": 0.5})
    from experiments.compare import load_run

    old = load_run("HEAD", ["a"], root=repo)
    assert old["a"]["gap"] == GOOD["gap"]
    with pytest.raises(ValueError, match="neither a results folder nor a git revision"):
        load_run("no-such-rev", ["a"], root=repo)
    claims = load_claims(reference)
    new = {"a": json.loads((repo / "results/a/metrics.json").read_text())}
    assert verdict_flips(claims, old, new)["id"].tolist() == ["a.gap"]


def test_verdict_of_a_string_metric_is_not_run():
    assert verdict(CLAIMS[0], {"margin": "oops"}) == ("not run", None)


def test_ratio_and_difference_rows():
    ratio = {**CLAIMS[0], "check": "ge", "threshold": 0.98, "over": "optimum"}
    assert verdict(ratio, {"margin": 49.0, "optimum": 50.0}) == ("yes", pytest.approx(0.98))
    assert verdict(ratio, {"margin": 40.0, "optimum": 50.0})[0] == "no"
    assert verdict(ratio, {"margin": 40.0})[0] == "not run"
    assert verdict(ratio, {"margin": 40.0, "optimum": 0})[0] == "not run"
    diff = {**CLAIMS[0], "check": "le", "threshold": 0, "minus": "smallest"}
    assert verdict(diff, {"margin": 20, "smallest": 20})[0] == "yes"
    assert verdict(diff, {"margin": 21, "smallest": 20})[0] == "no"


def test_a_confidence_interval_row_has_one_verdict():
    row = {**CLAIMS[0], "check": "interval_within", "metric": "lo_end",
           "metric_high": "hi_end", "lo": -0.25, "hi": 0.25}
    assert verdict(row, {"lo_end": -0.1, "hi_end": 0.2})[0] == "yes"
    assert verdict(row, {"lo_end": -0.1, "hi_end": 1.4})[0] == "no"  # one end outside: no
    assert verdict(row, {"lo_end": -0.1})[0] == "not run"
    table = claims_table([row], {"a": {"lo_end": -0.1, "hi_end": 1.4}})
    assert table.loc[0, "ours"] == "[-0.1, 1.4]" and table.loc[0, "rule"].startswith("95 % CI")


def _main_error(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    assert exc.value.code == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    return err


def test_bad_input_is_one_line_naming_the_file(tmp_path: Path, reference: Path, capsys):
    good, bad, empty = tmp_path / "good", tmp_path / "bad", tmp_path / "empty"
    _write(good, "a", GOOD)
    (bad / "a").mkdir(parents=True)
    (bad / "a" / "metrics.json").write_text('{"margin": 80.0,')
    empty.mkdir()
    err = _main_error(capsys, "--results", str(bad), "--reference", str(reference))
    assert str(bad / "a" / "metrics.json") in err
    err = _main_error(capsys, "--results", str(good), "--baseline", str(empty),
                      "--reference", str(reference))
    assert str(empty) in err and "no <pipeline>/metrics.json" in err
    err = _main_error(capsys, "--results", str(bad), "--baseline", str(good),
                      "--reference", str(reference))
    assert "metrics.json" in err


def test_the_summary_refuses_partial_results(tmp_path: Path, reference: Path, capsys):
    res = tmp_path / "res"
    _write(res, "a", {**GOOD, "run.profile": "quick", "run.overrides": ["profile=quick"],
                      "run.git_rev": "abc123"})
    err = _main_error(capsys, "--results", str(res), "--reference", str(reference))
    assert "a: profile=quick" in err and not (res / "summary.md").exists()
    main(["--results", str(res), "--reference", str(reference), "--allow-partial", "--quiet"])
    assert "abc123" in (res / "summary.md").read_text()
    _write(res, "a", {**GOOD, "run.profile": "full", "run.overrides": [], "run.git_rev": "d4"})
    main(["--results", str(res), "--reference", str(reference), "--quiet"])
    assert "revision(s) d4" in (res / "summary.md").read_text()


def test_a_diff_puts_the_environment_first_and_timings_apart(tmp_path: Path, reference: Path,
                                                            capsys):
    old, new = tmp_path / "old", tmp_path / "new"
    _write(old, "a", {**GOOD, "env.numpy": "2.0.0", "run.git_rev": "x"})
    _write(new, "a", {**GOOD, "margin": 81.0, "time_s": 2.0, "env.numpy": "2.1.0",
                      "run.git_rev": "y"})
    main(["--results", str(new), "--baseline", str(old), "--reference", str(reference)])
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert lines[1].startswith("**Environment changed:** numpy: 2.0.0 -> 2.1.0")
    assert "1 result metrics changed, 1 timings changed" in out
    assert "## Timings that changed" in out and "run.git_rev" not in out
    main(["--results", str(new), "--baseline", str(old), "--reference", str(reference),
          "--no-timings"])
    out = capsys.readouterr().out
    assert "Timings that changed" not in out and "| a | time_s" not in out
