"""Shared fixtures: contact scenes, the hpp-centroidal-dynamics oracle, the pipeline runner and
the Hydra compose helpers (:func:`hydra_config`, :func:`hydra_config_error`)."""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from oracles import FEET_P_ORACLE as FEET_P
from oracles import HANDS_P_ORACLE as HANDS_P

import cwslib
from experiments.config import ConfigError, validate

ROOT = Path(__file__).resolve().parents[1]

#: ``run_pipeline(name, *overrides, cwd=None, timeout=900)``: see :func:`run_pipeline`.
RunPipeline = Callable[..., subprocess.CompletedProcess]


def hydra_config(pipeline: str, *overrides: str) -> Any:
    """The config of ``conf/<pipeline>`` composed by Hydra with ``overrides``, as its
    dataclasses (not validated). Imports ``experiments.<pipeline>`` first, which registers
    the pipeline's schema in Hydra's ConfigStore. Test files import it:
    ``from conftest import hydra_config``."""
    importlib.import_module(f"experiments.{pipeline}")
    with initialize_config_dir(str(ROOT / "conf" / pipeline), version_base="1.3"):
        dcfg = compose("config", overrides=list(overrides))
    return OmegaConf.to_object(dcfg)


def hydra_config_error(pipeline: str, *overrides: str) -> ConfigError:
    """The :class:`~experiments.config.ConfigError` that ``validate`` raises on
    :func:`hydra_config` ``(pipeline, *overrides)`` (the test fails if none is raised)."""
    with pytest.raises(ConfigError) as exc:
        validate(hydra_config(pipeline, *overrides))
    return exc.value


@pytest.fixture
def feet():
    """Four contacts at (+-0.1, +-0.05, 0), normal +z, mu 0.5, 4 edges (default tangent)."""
    return [cwslib.Contact(p, [0.0, 0.0, 1.0], 0.5) for p in FEET_P]


@pytest.fixture
def feet_and_hands():
    """The hpp oracle stance of ``tests/oracles.py``: four feet plus hands at (0.4, +-0.2, 1.0)
    with normal -x."""
    return [cwslib.Contact(p, [0.0, 0.0, 1.0], 0.5) for p in FEET_P] + [
        cwslib.Contact(p, [-1.0, 0.0, 0.0], 0.5) for p in HANDS_P
    ]


@pytest.fixture
def hpp():
    """The hpp_centroidal_dynamics module (preloaded with ctypes), or skip."""
    from oracles import require_hpp

    return require_hpp()


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


@pytest.fixture(scope="session")
def run_pipeline(tmp_path_factory) -> RunPipeline:
    """``run_pipeline(name, *overrides, cwd=None, timeout=900)`` runs
    ``python -m experiments.<name> *overrides`` in a subprocess (this checkout first on the
    path) and returns the completed process (output captured as text). ``cwd`` defaults to a
    fresh temporary folder, so Hydra's ``outputs/`` never lands in the repository."""

    def run(name: str, *overrides: str, cwd: Path | None = None,
            timeout: float = 900) -> subprocess.CompletedProcess:
        if cwd is None:
            cwd = tmp_path_factory.mktemp(name.replace(".", "_"))
        return subprocess.run(
            [sys.executable, "-m", f"experiments.{name}", *overrides],
            cwd=cwd, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
            text=True, timeout=timeout,
        )

    return run


@pytest.fixture(scope="session")
def quick_pipeline(run_pipeline, tmp_path_factory) -> Callable[..., Path]:
    """``quick_pipeline(name, *overrides, fresh=False)``: a successful ``profile=quick`` run of
    a pipeline into ``<tmp>/results/<name>`` (returned). Runs are made once per session and
    ``(name, overrides)``; each call returns its own copy (tests may write into it).
    ``fresh=True`` makes a new run instead (the determinism test's second process)."""
    made: dict[tuple[str, ...], Path] = {}

    def make(name: str, *overrides: str) -> Path:
        work = tmp_path_factory.mktemp(name)
        out = work / "results" / name
        proc = run_pipeline(name, "profile=quick", f"out_dir={out}", *overrides, cwd=work)
        assert proc.returncode == 0, proc.stderr[-3000:]
        return out

    def run(name: str, *overrides: str, fresh: bool = False) -> Path:
        if fresh:
            return make(name, *overrides)
        key = (name, *overrides)
        if key not in made:
            made[key] = make(name, *overrides)
        copy = tmp_path_factory.mktemp(f"{name}_copy") / "results" / name
        shutil.copytree(made[key], copy)
        return copy

    return run
