"""Independent tasks of one pipeline run on worker processes (joblib's loky backend).

A pipeline whose cases do not depend on each other (the grasp optimizations) hands them to
:func:`run_cases`: each task runs inside :func:`experiments.io.stage` in a worker whose BLAS is
single-threaded (loky limits it), the longest first so the workers finish close together, and
the results come back by name in the caller's order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from experiments.io import progress, stage

__all__ = ["run_cases"]

Task = tuple[Callable[..., Any], tuple, dict]
"""``(fn, args, kwargs)`` of one task."""


def _staged(name: str, fn: Callable[..., Any], args: tuple, kwargs: dict) -> tuple[str, Any]:
    """``(name, fn(*args, **kwargs))`` inside :func:`stage` (a worker's task)."""
    with stage(name):
        return name, fn(*args, **kwargs)


def run_cases(tasks: dict[str, Task], n_jobs: int, longest_first: Sequence[str] = (),
              desc: str = "cases") -> dict[str, Any]:
    """Run independent ``name -> (fn, args, kwargs)`` tasks on ``n_jobs`` worker processes
    (``longest_first`` names first, in that order; ``n_jobs=1``: one after the other in this
    process) and return their results by name, in the order of ``tasks``."""
    from joblib import Parallel, delayed

    rank = {name: k for k, name in enumerate(longest_first)}
    order = sorted(tasks, key=lambda name: rank.get(name, len(rank)))
    jobs = (delayed(_staged)(name, *tasks[name]) for name in order)
    runner = Parallel(n_jobs=min(n_jobs, len(tasks)) or 1, return_as="generator_unordered")
    done = dict(progress(runner(jobs), desc, total=len(tasks)))
    return {name: done[name] for name in tasks}
