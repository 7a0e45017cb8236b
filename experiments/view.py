"""An interactive look at committed results in meshcat, from the tables alone (no solve).

``python -m experiments.view <pipeline> [--case CASE] [--show NAME] [--html FILE] [--list]
[--host HOST]`` draws ``results/<pipeline>/tables`` (or the ``tables`` of a results folder
given as a path) in meshcat: robots from their URDF meshes, terrain, contacts with friction
cones, forces, and the motion as a meshcat animation (play, pause and scrub it in the viewer's
"Animations" controls). Pipelines: walls, grasp_arm, posture, grasp, walking,
grasp_reachability, lyapunov (one module each in :mod:`experiments.scenes`).

* ``--list`` prints the viewable pipelines, their cases and ``--show`` choices;
* ``--case`` picks the case (default: the first listed), ``--show`` the variant visible first
  (the others are hidden nodes, switched on in the viewer's scene tree); ``--posture`` is the
  posture pipeline's name for ``--show``;
* ``--html FILE`` writes meshcat's self-contained static page (viewer script, scene and
  animation inlined; opens offline in any browser) instead of serving;
* otherwise a meshcat server listens on ``--host`` (default 127.0.0.1; the URL is printed)
  until Ctrl-C, or returns at once with ``--no-wait``; ``--zmq-url`` uses a running server.

A wrong pipeline, case or choice lists the valid ones; bad options are one-line errors; both
exit with status 2.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from experiments.scenes import PIPELINES, scene_module
from experiments.scenes.common import OfflineWindow, Timeline
from experiments.scenes.posture import (
    CaseTables,
    build_scene,
    load_case,
    play,
    robot_models,
)
from experiments.scenes.posture import cases as viewable_cases

__all__ = ["CaseTables", "build_scene", "load_case", "main", "play", "robot_models",
           "viewable_cases"]

RESULTS = Path(__file__).resolve().parents[1] / "results"


class UsageError(Exception):
    """A bad command line: one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="python -m experiments.view", description=__doc__.split("\n\n")[0],
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pipeline", nargs="?",
                    help=f"one of {', '.join(PIPELINES)}, or a results folder path")
    ap.add_argument("--case", help="case to show (default: the first --list prints)")
    ap.add_argument("--show", help="variant visible first (walking: the plan; posture: the "
                    "posture)")
    ap.add_argument("--posture", help="posture pipeline: the posture shown first (--show)")
    ap.add_argument("--html", metavar="FILE", help="write a self-contained static page")
    ap.add_argument("--list", action="store_true", help="print pipelines, cases, choices")
    ap.add_argument("--host", default="127.0.0.1", help="address the server listens on")
    ap.add_argument("--zmq-url", help="an already running meshcat-server (tcp://...)")
    ap.add_argument("--play", type=float, default=0.0, metavar="SECONDS",
                    help="posture: also move the live robot through the postures")
    ap.add_argument("--no-wait", action="store_true", help="return after loading the scene")
    return ap


# ----------------------------------------------------------------------------- resolution
def _compact(names: Sequence[str], limit: int = 12) -> str:
    if len(names) <= limit:
        return ", ".join(names)
    return f"{', '.join(names[:4])}, ..., {names[-1]} ({len(names)} in all)"


def _markers() -> str:
    order = sorted(PIPELINES, key=lambda p: p != "posture")  # today's message first
    return ", ".join(f"{scene_module(p).MARKER} ({p})" for p in order)


def resolve(name: str) -> tuple[str, Path, ModuleType]:
    """``(pipeline, tables folder, scene module)`` of a pipeline name or a results folder."""
    path = Path(name)
    if name in PIPELINES and not (path / "tables").is_dir():
        tables = RESULTS / name / "tables"
        if not tables.is_dir():
            raise UsageError(f"no committed tables for {name} ({tables} is absent)")
        return name, tables, scene_module(name)
    if not (path / "tables").is_dir():
        raise UsageError(f"unknown pipeline {name!r} (viewable: {', '.join(PIPELINES)}; or a "
                         "results folder with a tables/ folder)")
    tables = path / "tables"
    order = sorted(PIPELINES, key=lambda p: p != path.name)  # the folder's own name first
    for p in order:
        module = scene_module(p)
        if module.detect(tables):
            return p, tables, module
    raise UsageError(f"nothing to view in {tables}: no {_markers()}")


def _choose(module: ModuleType, tables: Path, args: argparse.Namespace,
            pipeline: str) -> tuple[str, str | None]:
    cases = module.cases(tables)
    if not cases:
        raise UsageError(f"nothing to view in {tables}: no {module.MARKER}")
    case = args.case if args.case is not None else cases[0]
    if case not in cases:
        raise UsageError(f"--case {case!r}: no such case of {pipeline} (have "
                         f"{_compact(cases)})")
    if args.posture is not None and pipeline != "posture":
        raise UsageError(f"--posture is for the posture pipeline; {pipeline} takes --show")
    flag, show = ("--posture", args.posture) if args.posture is not None else ("--show",
                                                                             args.show)
    if show is None:
        return case, None
    options = module.choices(tables, case)
    if show not in options:
        have = f"have {', '.join(options)}" if options else "nothing to choose"
        raise UsageError(f"{flag} {show!r}: no such {module.CHOICE} in {case} ({have})")
    return case, show


def list_scenes(pipelines: Sequence[str]) -> str:
    """The ``--list`` text of ``pipelines``."""
    lines = []
    for p in pipelines:
        module, tables = scene_module(p), RESULTS / p / "tables"
        cases = module.cases(tables) if tables.is_dir() else []
        lines.append(f"{p}: {module.TITLE}")
        if not cases:
            lines.append(f"  no committed tables ({tables})")
            continue
        lines.append(f"  --case: {_compact(cases)} (default {cases[0]})")
        options = module.choices(tables, cases[0])
        if options:
            lines.append(f"  --show ({module.CHOICE}): {', '.join(options)} (default "
                         f"{options[0]})")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- CLI
def _live_viewer(args: argparse.Namespace) -> tuple[Any, Any]:
    import meshcat

    from experiments.scenes.common import start_server

    if args.zmq_url:
        return meshcat.Visualizer(zmq_url=args.zmq_url), None
    proc, zmq_url, _ = start_server(args.host)
    return meshcat.Visualizer(zmq_url=zmq_url), proc


def _serve(args: argparse.Namespace, viewer: Any, module: ModuleType, tables: Path,
           case: str, show: str | None) -> None:
    if args.play > 0 and hasattr(module, "play_live"):
        module.play_live(viewer, tables, case, show, args.play)
    if not args.no_wait:
        # SIGTERM exits normally, so that the server started here is stopped
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass


def _run(args: argparse.Namespace, make_viewer: Callable[[str | None], Any] | None) -> int:
    if args.list:
        if args.pipeline is not None and args.pipeline not in PIPELINES:
            raise UsageError(f"unknown pipeline {args.pipeline!r} (viewable: "
                             f"{', '.join(PIPELINES)})")
        print(list_scenes([args.pipeline] if args.pipeline else PIPELINES))
        return 0
    if args.pipeline is None:
        raise UsageError(f"which pipeline? ({', '.join(PIPELINES)}; --list shows the cases)")
    pipeline, tables, module = resolve(args.pipeline)
    case, show = _choose(module, tables, args, pipeline)
    timeline = Timeline()
    if args.html:
        import meshcat

        viewer = meshcat.Visualizer(window=OfflineWindow())
        summary = module.build(viewer, tables, case, show, timeline)
        timeline.send(viewer)
        out = Path(args.html)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(viewer.static_html())
        print(f"{out}: {pipeline} {summary}; animation {timeline.duration:.1f} s", flush=True)
        return 0
    proc = None
    if make_viewer is not None:
        viewer = make_viewer(args.zmq_url)
    else:
        viewer, proc = _live_viewer(args)
    try:
        summary = module.build(viewer, tables, case, show, timeline)
        timeline.send(viewer)
        print(f"meshcat: {viewer.url()}  ({pipeline} {summary})", flush=True)
        _serve(args, viewer, module, tables, case, show)
    finally:
        if proc is not None:
            proc.kill()
            proc.wait()
    return 0


def main(argv: Sequence[str] | None = None,
         make_viewer: Callable[[str | None], Any] | None = None) -> int:
    """Command line; ``make_viewer(zmq_url)`` builds the live viewer (default: a
    ``meshcat.Visualizer`` on a server started here, listening on ``--host``)."""
    try:
        return _run(_parser().parse_args(argv), make_viewer)
    except UsageError as exc:
        print(f"python -m experiments.view: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
