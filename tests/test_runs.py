"""Runs a user can trust (issue 21): where a run writes, unknown keys, exit codes, interrupts."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from omegaconf import open_dict

from experiments.app import run_context

ROOT = Path(__file__).resolve().parents[1]
PIPELINES = ["cws", "walking", "grasp_scaling", "grasp", "posture", "grasp_reachability",
             "walls", "grasp_arm", "lyapunov"]


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha1(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _context(pipeline: str, overrides: list[str], tmp_path: Path):
    import importlib

    importlib.import_module(f"experiments.{pipeline}")
    with initialize_config_dir(str(ROOT / "conf" / pipeline), version_base="1.3"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = str(tmp_path)
    HydraConfig.instance().set_config(cfg)
    try:
        return run_context(pipeline, cfg.out_dir)
    finally:
        HydraConfig.instance().cfg = None


@pytest.mark.parametrize("pipeline", PIPELINES)
def test_only_a_plain_full_run_writes_results(pipeline: str, tmp_path: Path):
    plain = _context(pipeline, [], tmp_path)
    assert plain.canonical and plain.out_dir == Path(f"results/{pipeline}")
    if pipeline != "grasp_scaling":  # its sweeps pick sizes through +sweep=, not a profile
        quick = _context(pipeline, ["profile=quick"], tmp_path)
        assert not quick.canonical and quick.profile == "quick"
        assert quick.out_dir == tmp_path / "results" / pipeline
    explicit = _context(pipeline, ["profile=quick", "out_dir=/tmp/x"]
                        if pipeline != "grasp_scaling" else ["out_dir=/tmp/x"], tmp_path)
    assert explicit.canonical and explicit.out_dir == Path("/tmp/x")


def _run(*args: str, cwd: Path, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=600, **kw)


@pytest.mark.parametrize("pipeline", PIPELINES)
def test_a_plus_key_is_a_config_error(pipeline: str, tmp_path: Path):
    proc = _run(f"experiments.{pipeline}", "+bogus.key=1", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "bogus" in proc.stderr and "Traceback" not in proc.stderr


def test_hydra_own_errors_exit_2(tmp_path: Path):
    for override in ("profile=nonexistent", "contacts.muu=1"):
        proc = _run("experiments.cws", override, cwd=tmp_path)
        assert proc.returncode == 2, (override, proc.stderr[-2000:])


@pytest.mark.slow
def test_a_quick_run_from_the_repository_leaves_results_alone(tmp_path: Path):
    before = _digest(ROOT / "results" / "cws")
    proc = _run("experiments.cws", "profile=quick", f"hydra.run.dir={tmp_path}", cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _digest(ROOT / "results" / "cws") == before
    assert "writing to" in proc.stderr
    metrics = json.loads((tmp_path / "results" / "cws" / "metrics.json").read_text())
    assert metrics["run.profile"] == "quick" and metrics["run.overrides"] == ["profile=quick"]
    for key in ("run.git_rev", "run.git_dirty", "run.started", "run.duration_s", "env.numpy",
                "env.clarabel", "env.cpu", "env.python", "env.threads.OMP_NUM_THREADS"):
        assert key in metrics, key


@pytest.mark.slow
def test_an_interrupt_exits_130_and_says_so(tmp_path: Path):
    out = tmp_path / "results" / "cws"
    # The child gets SIGINT's default disposition: a test run started in the background (`cmd &`
    # in a script, nohup) inherits SIGINT ignored, and Python keeps an ignored SIGINT ignored.
    proc = subprocess.Popen([sys.executable, "-m", "experiments.cws", "profile=quick",
                             f"out_dir={out}", f"hydra.run.dir={tmp_path / 'run'}"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stdout is not None
    lines = []
    deadline = time.time() + 300
    for line in proc.stdout:  # wait until the first stage has started
        lines.append(line)
        if "stage " in line or time.time() > deadline:
            break
    time.sleep(1.0)
    # A SIGINT that lands inside a native solver call can be consumed there (seen once under
    # load: the run went on to the end), so the signal is repeated, as a user repeats ctrl-c,
    # until the process ends.
    rest = ""
    for _ in range(60):
        proc.send_signal(signal.SIGINT)
        try:
            rest, _ = proc.communicate(timeout=2)
            break
        except subprocess.TimeoutExpired:
            continue
    else:
        rest, _ = proc.communicate(timeout=120)
    text = "".join(lines) + rest
    assert proc.returncode == 130, text[-3000:]
    assert "Traceback" not in text
    status = json.loads((tmp_path / "results" / ".status" / "cws.json").read_text())
    assert status["status"] == "interrupted"
    assert not (out / "metrics.json").exists()
    assert not list((tmp_path / "results").glob(".cws.staging-*"))


def test_an_unknown_fallback_variant_is_a_config_error(tmp_path: Path):
    before = _digest(ROOT / "results" / "lyapunov")
    proc = _run("experiments.lyapunov", "verify.fallback_variants=[bogus]",
                f"hydra.run.dir={tmp_path}", cwd=ROOT)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "verify.fallback_variants" in proc.stderr and "bogus" in proc.stderr
    assert _digest(ROOT / "results" / "lyapunov") == before


def test_git_dirty_ignores_results_and_dvc_lock(tmp_path: Path):
    """`dvc repro` rewrites dvc.lock after every stage: later stages must not read dirty."""
    from experiments.provenance import git_state

    def git(*args: str) -> None:
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path,
                       check=True, capture_output=True)

    (tmp_path / "results").mkdir()
    for name in ("a.py", "dvc.lock", "results/m.json"):
        (tmp_path / name).write_text("0\n")
    git("init", "-q")
    git("add", "-A")
    git("commit", "-qm", "init")
    (tmp_path / "dvc.lock").write_text("1\n")
    (tmp_path / "results/m.json").write_text("1\n")
    rev, dirty = git_state(tmp_path)
    assert len(rev) == 40 and not dirty
    (tmp_path / "a.py").write_text("1\n")
    assert git_state(tmp_path)[1]
