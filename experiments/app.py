"""The one entry point every pipeline's Hydra ``main`` calls: validate, resolve, run, write."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from experiments.config import ConfigError, validate
from experiments.io import ResultWriter, run_guarded

__all__ = ["resolve_out_dir", "run_app", "validated_config"]


def resolve_out_dir(pipeline: str, out_dir: str) -> Path:
    """``out_dir``, except under a Hydra multirun without an explicit ``out_dir=`` override:
    then each job writes into its own Hydra folder (``.../<job>/results/<pipeline>``)."""
    try:
        hc = HydraConfig.get()
    except ValueError:
        return Path(out_dir)
    if hc.mode == RunMode.MULTIRUN and not any(o.startswith("out_dir=")
                                               for o in hc.overrides.task):
        return Path(hc.runtime.output_dir) / "results" / pipeline
    return Path(out_dir)


def validated_config(dcfg: DictConfig) -> Any:
    """The composed config as its dataclasses, validated; a bad value exits with status 2
    and a message naming the key, before any solve."""
    try:
        cfg = validate(OmegaConf.to_object(dcfg))
    except ConfigError as exc:
        print(f"config error: {exc}", file=sys.stderr)
        sys.exit(2)
    return cfg


def run_app(dcfg: DictConfig, run: Callable[[Any, ResultWriter], dict], pipeline: str) -> None:
    """Validate the composed config (:func:`validated_config`), then run the pipeline and
    write its results atomically (exit 1 naming the stage)."""
    cfg = validated_config(dcfg)

    def body(writer: ResultWriter) -> None:
        writer.add_metrics(run(cfg, writer))

    run_guarded(resolve_out_dir(pipeline, cfg.out_dir), body)
