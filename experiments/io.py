"""The results contract: atomic writes of ``results/<pipeline>/{metrics.json,tables,figures}``.

A pipeline writes into a staging folder beside its results; :meth:`ResultWriter.commit`
swaps each part in with ``os.replace`` only after the run succeeded. A failed run removes the
staging folder, so earlier results stay untouched, and records its status (stage, message) in
``results/.status/<pipeline>.json`` (not tracked by git).
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import pandas as pd

__all__ = ["GZIP", "TABLE_FLOAT_FORMAT", "ResultWriter", "atomic_write_text", "progress",
           "report_failure", "run_guarded"]

T = TypeVar("T")

log = logging.getLogger("cws")

#: How every table writes floats (ten significant digits).
TABLE_FLOAT_FORMAT = "%.10g"
#: The compression of a large table: gzip, level 9, no time stamp (the bytes depend on the
#: content only).
GZIP = {"method": "gzip", "compresslevel": 9, "mtime": 0}


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _status_path(out_dir: Path) -> Path:
    return out_dir.parent / ".status" / f"{out_dir.name}.json"


def report_failure(out_dir: Path, stage: str, message: str, status: str = "failed") -> None:
    """Print the failure to stderr and record it (``failed`` or ``interrupted``) in the
    status file."""
    print(f"{'error' if status == 'failed' else status} [{out_dir.name}/{stage}]: {message}",
          file=sys.stderr)
    record = {"status": status, "stage": stage, "message": message, "time": time.time()}
    atomic_write_text(_status_path(out_dir), json.dumps(record, indent=2) + "\n")


class ResultWriter:
    """Stages a pipeline's results and swaps them in atomically.

    Parameters
    ----------
    out_dir : path
        ``results/<pipeline>``.
    """

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.parent.mkdir(parents=True, exist_ok=True)
        self.stage_dir = Path(
            tempfile.mkdtemp(dir=self.out_dir.parent, prefix=f".{self.out_dir.name}.staging-")
        )
        (self.stage_dir / "tables").mkdir()
        (self.stage_dir / "figures").mkdir()
        self.metrics: dict[str, float | int | bool | str] = {}

    def add_metrics(self, metrics: Mapping[str, Any]) -> None:
        """Add flat scalar metrics (or a list of strings, e.g. ``run.overrides``); nested
        values or non-finite floats are rejected."""
        for key, value in metrics.items():
            if hasattr(value, "item"):
                value = value.item()
            if isinstance(value, list) and all(isinstance(v, str) for v in value):
                self.metrics[key] = list(value)  # run.overrides: the one list of strings
                continue
            if not isinstance(value, bool | int | float | str):
                raise TypeError(f"metric {key!r} is not a scalar: {value!r}")
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"metric {key!r} is not finite: {value}")
            self.metrics[key] = value

    def table(self, name: str, frame: pd.DataFrame, compress: bool = False) -> Path:
        """Stage ``tables/<name>.csv``; with ``compress``, ``tables/<name>.csv.gz`` (the same
        text gzip-compressed, reproducibly: no time stamp; ``pandas.read_csv`` reads it)."""
        path = self.stage_dir / "tables" / f"{name}.csv{'.gz' if compress else ''}"
        frame.to_csv(path, index=False, float_format=TABLE_FLOAT_FORMAT,
                     compression=GZIP if compress else None)
        return path

    @property
    def tables_dir(self) -> Path:
        """Staged tables folder (plots read tables from here before the commit)."""
        return self.stage_dir / "tables"

    @property
    def figures_dir(self) -> Path:
        """Staged figures folder."""
        return self.stage_dir / "figures"

    def commit(self) -> None:
        """Swap the staged results in, part by part, each with ``os.replace``."""
        metrics = self.stage_dir / "metrics.json"
        metrics.write_text(json.dumps(self.metrics, indent=2, sort_keys=True) + "\n")
        self.out_dir.mkdir(parents=True, exist_ok=True)
        for part in ("tables", "figures"):
            target = self.out_dir / part
            old = self.stage_dir / f"{part}.old"
            if target.exists():
                os.replace(target, old)
            os.replace(self.stage_dir / part, target)
        os.replace(metrics, self.out_dir / "metrics.json")
        shutil.rmtree(self.stage_dir, ignore_errors=True)
        status = {"status": "ok", "time": time.time()}
        atomic_write_text(_status_path(self.out_dir), json.dumps(status, indent=2) + "\n")

    def discard(self) -> None:
        """Remove the staging folder (earlier results are untouched)."""
        shutil.rmtree(self.stage_dir, ignore_errors=True)


class StageError(RuntimeError):
    """Wraps a failure with the pipeline stage it happened in."""

    def __init__(self, stage: str, cause: BaseException) -> None:
        self.stage = stage
        self.cause = cause
        super().__init__(f"{stage}: {cause}")


@contextmanager
def stage(name: str):
    """Log the stage's start and end (console and the Hydra ``.log`` file) and tag any
    exception raised inside with the stage name."""
    t0 = time.perf_counter()
    log.info("stage %s ...", name)
    try:
        yield
    except StageError:
        raise
    except Exception as exc:  # noqa: BLE001 - re-raised with the stage attached
        raise StageError(name, exc) from exc
    log.info("stage %s done in %.1f s", name, time.perf_counter() - t0)


def run_guarded(out_dir: str | Path, body: Callable[[ResultWriter], None]) -> None:
    """Run ``body(writer)``; commit on success, else discard, report and exit non-zero
    (1 for a failed stage, 130 for an interrupt, with the status file saying which)."""
    out = Path(out_dir)
    writer = ResultWriter(out)
    try:
        body(writer)
        writer.commit()
    except StageError as exc:
        writer.discard()
        report_failure(out, exc.stage, f"{type(exc.cause).__name__}: {exc.cause}")
        if os.environ.get("CWS_TRACEBACK"):
            traceback.print_exception(exc.cause)
        sys.exit(1)
    except KeyboardInterrupt:
        writer.discard()
        report_failure(out, "run", "interrupted; earlier results untouched", "interrupted")
        sys.exit(130)
    except BaseException:
        writer.discard()
        raise
    print(f"wrote {out}/metrics.json, {out}/tables, {out}/figures")


__all__ += ["StageError", "stage"]


def progress(items: Iterable[T], desc: str, total: int | None = None,
             every_s: float = 10.0) -> Iterator[T]:
    """Iterate ``items`` showing progress: a tqdm bar on a terminal, else a plain log line
    (``desc: k/n, elapsed``) at most every ``every_s`` seconds and at the end, which lands in
    the Hydra ``.log`` file too."""
    if total is None and hasattr(items, "__len__"):
        total = len(items)  # type: ignore[arg-type]
    if sys.stderr.isatty():
        from tqdm import tqdm

        yield from tqdm(items, desc=desc, total=total, leave=False)
        return
    t0 = last = time.perf_counter()
    k = 0
    for k, item in enumerate(items, start=1):
        yield item
        now = time.perf_counter()
        if now - last >= every_s:
            log.info("%s: %d/%s, %.0f s", desc, k, total if total is not None else "?", now - t0)
            last = now
    log.info("%s: %d/%s done in %.1f s", desc, k, total if total is not None else k,
             time.perf_counter() - t0)
