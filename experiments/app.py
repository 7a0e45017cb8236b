"""The one entry point every pipeline's Hydra ``main`` calls: validate, resolve, run, write.

Where a run writes (:func:`resolve_out_dir`): into ``results/<pipeline>/`` only when it is the
full profile with no overrides (what ``dvc repro`` runs) or when ``out_dir=`` says so
explicitly; any other run writes into its Hydra run folder
(``outputs/<pipeline>/<date>/results/<pipeline>``) and says so. Every ``metrics.json`` records
how it was made (:mod:`experiments.provenance`).

Exit codes (:func:`launch`): 0 success, 1 a run failure (the stage is named, earlier results
stay), 2 a configuration error (ours or Hydra's own), 130 an interrupt.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, ListConfig, OmegaConf

from experiments.config import ConfigError, validate
from experiments.io import ResultWriter, run_guarded
from experiments.provenance import environment_record, run_record

__all__ = ["RunContext", "launch", "resolve_out_dir", "run_app", "run_context", "unknown_keys",
           "validated_config"]

#: Set when a pipeline's task function starts: an exit 1 before that is Hydra's own
#: configuration error (exit 2 by :func:`launch`).
_TASK_STARTED = False


@dataclasses.dataclass(frozen=True)
class RunContext:
    """Where a run writes and how it was asked for."""

    out_dir: Path
    profile: str
    overrides: list[str]
    canonical: bool  # writes the committed results (full profile, no overrides) or out_dir=
    started: float


def _hydra() -> Any:
    try:
        return HydraConfig.get()
    except ValueError:
        return None


def run_context(pipeline: str, out_dir: str) -> RunContext:
    """The run's output folder and provenance (see the module docstring).

    Outside Hydra (a direct call), ``out_dir`` is used as given. Under a multirun without an
    explicit ``out_dir=``, each job writes into its own Hydra folder.
    """
    hc = _hydra()
    started = time.time()
    if hc is None:
        return RunContext(Path(out_dir), "full", [], True, started)
    overrides = list(hc.overrides.task)
    profile = str(hc.runtime.choices.get("profile") or "full")
    explicit = any(o.lstrip("+~").startswith("out_dir=") for o in overrides)
    job_dir = Path(hc.runtime.output_dir) / "results" / pipeline
    if explicit:
        return RunContext(Path(out_dir), profile, overrides, True, started)
    if hc.mode == RunMode.MULTIRUN:
        return RunContext(job_dir, profile, overrides, False, started)
    plain = profile == "full" and all(o in ("profile=full",) for o in overrides)
    if plain:
        return RunContext(Path(out_dir), profile, overrides, True, started)
    print(f"[{pipeline}] profile={profile}, overrides {overrides}: writing to {job_dir} "
          f"(results/ holds only full-profile runs without overrides; out_dir=... to choose)",
          file=sys.stderr)
    return RunContext(job_dir, profile, overrides, False, started)


def resolve_out_dir(pipeline: str, out_dir: str) -> Path:
    """The folder a run of ``pipeline`` writes into (:func:`run_context`)."""
    return run_context(pipeline, out_dir).out_dir


def _child(node: DictConfig | ListConfig, key: Any) -> Any:
    return node._get_node(key)  # the raw child node: interpolations unresolved


def unknown_keys(node: Any, path: str = "") -> Iterator[str]:
    """Dotted keys of the composed config that its schema does not declare (``+key=`` adds a
    key Hydra does not check)."""
    if isinstance(node, DictConfig):
        schema = OmegaConf.get_type(node)
        declared = ({f.name for f in dataclasses.fields(schema)}
                    if schema is not None and dataclasses.is_dataclass(schema) else None)
        for key in node.keys():
            if declared is not None and key not in declared:
                yield f"{path}{key}"
            else:
                yield from unknown_keys(_child(node, key), f"{path}{key}.")
    elif isinstance(node, ListConfig):
        for i in range(len(node)):
            yield from unknown_keys(_child(node, i), f"{path}{i}.")


def _config_error(message: str) -> None:
    print(f"config error: {message}", file=sys.stderr)
    sys.exit(2)


def validated_config(dcfg: DictConfig) -> Any:
    """The composed config as its dataclasses, validated; an unknown key or a bad value exits
    with status 2 and a message naming the key, before any solve."""
    global _TASK_STARTED
    _TASK_STARTED = True
    extra = list(unknown_keys(dcfg))
    if extra:
        _config_error(f"{', '.join(extra)}: not a setting of this pipeline (a '+' override "
                      "adds a key no code reads; check the spelling against --cfg job)")
    try:
        return validate(OmegaConf.to_object(dcfg))
    except ConfigError as exc:
        _config_error(str(exc))


def run_app(dcfg: DictConfig, run: Callable[[Any, ResultWriter], dict], pipeline: str) -> None:
    """Validate the composed config (:func:`validated_config`), then run the pipeline and
    write its results atomically with their provenance (exit 1 naming the stage)."""
    cfg = validated_config(dcfg)
    ctx = run_context(pipeline, cfg.out_dir)

    def body(writer: ResultWriter) -> None:
        writer.add_metrics(run(cfg, writer))
        writer.add_metrics(environment_record())
        writer.add_metrics(run_record(ctx.profile, ctx.overrides, ctx.started))

    run_guarded(ctx.out_dir, body)


def launch(main: Callable[[], Any]) -> None:
    """Run a Hydra ``main`` with this workspace's exit codes: Hydra's own configuration errors
    (before the task starts) exit 2 instead of 1."""
    try:
        main()
    except SystemExit as exc:
        if exc.code == 1 and not _TASK_STARTED:
            sys.exit(2)
        raise
