"""Shared pieces of the structured Hydra configs: validation that names the offending key.

Every pipeline's config is a tree of dataclasses registered in Hydra's ConfigStore, so
OmegaConf rejects unknown keys and wrong types while composing. Range checks live in each
dataclass's ``checks()`` and run through :func:`validate` before any solve, each on
its own. :func:`to_spec` turns a config dataclass into the library's spec by keyword.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")

__all__ = ["ConfigError", "Check", "validate", "positive_definite", "positive", "nonnegative",
           "at_least", "to_spec"]

#: A check: (field name, condition, message shown when it does not hold). The condition is a
#: callable evaluated on its own by :func:`validate` (a bool is accepted too), so a malformed
#: value (a list too short to index, a ragged matrix) fails its own check with its key.
Check = tuple[str, Callable[[], object] | bool, str]


class ConfigError(ValueError):
    """A configuration value is out of range; the message starts with the full key."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        super().__init__(f"{key}: {message}")


def positive_definite(matrix: Any) -> bool:
    """True when ``matrix`` is a symmetric positive definite square matrix."""
    try:
        M = np.asarray(matrix, dtype=float)
        if M.ndim != 2 or M.shape[0] != M.shape[1] or not np.allclose(M, M.T):
            return False
        np.linalg.cholesky(M)
        return True
    except (ValueError, np.linalg.LinAlgError):
        return False


def positive(obj: Any, *names: str) -> list[Check]:
    """``name > 0`` for each field ``name`` of ``obj``."""
    return [(n, lambda n=n: getattr(obj, n) > 0, f"must be > 0, got {getattr(obj, n)}")
            for n in names]


def at_least(obj: Any, bound: float, *names: str) -> list[Check]:
    """``name >= bound`` for each field ``name`` of ``obj``."""
    return [(n, lambda n=n: getattr(obj, n) >= bound,
             f"must be >= {bound}, got {getattr(obj, n)}") for n in names]


def nonnegative(obj: Any, *names: str) -> list[Check]:
    """``name >= 0`` for each field ``name`` of ``obj``."""
    return at_least(obj, 0, *names)


def _frozen(value: Any) -> Any:
    """Lists as tuples (recursively), dict values likewise: the library's frozen specs."""
    if isinstance(value, list | tuple):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, dict):
        return {k: _frozen(v) for k, v in value.items()}
    return value


def to_spec(spec_cls: type[T], cfg: Any, **given: Any) -> T:
    """A library spec dataclass built by keyword from the config dataclass ``cfg``.

    Every field of ``spec_cls`` is taken from ``given`` when there (nested specs, conversions),
    else from the same-named field of ``cfg`` (lists become tuples); a field ``cfg`` does not
    have keeps the spec's default.
    """
    kwargs = {f.name: given[f.name] if f.name in given else _frozen(getattr(cfg, f.name))
              for f in dataclasses.fields(spec_cls)  # type: ignore[arg-type]
              if f.name in given or hasattr(cfg, f.name)}
    return spec_cls(**kwargs)


def _holds(condition: Callable[[], object] | bool) -> tuple[bool, str]:
    """Whether a check's condition holds, and why not when evaluating it raised."""
    try:
        return bool(condition() if callable(condition) else condition), ""
    except Exception as exc:  # noqa: BLE001 - a malformed value fails its own check
        return False, f" ({type(exc).__name__}: {exc})"


def _walk(obj: Any, path: str) -> Iterator[tuple[str, Check]]:
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            yield from _walk(getattr(obj, f.name), f"{path}{f.name}.")
        checks = getattr(obj, "checks", None)
        if callable(checks):
            try:
                listed = list(checks())
            except Exception as exc:  # noqa: BLE001 - reported with the dataclass's key
                listed = [("", False, f"malformed ({type(exc).__name__}: {exc})")]
            for check in listed:
                yield path, check
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _walk(v, f"{path}{k}.")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _walk(v, f"{path}{i}.")


def validate(cfg: Any) -> None:
    """Run every check of every ``checks()`` in the dataclass tree, each on its own; raise
    :class:`ConfigError` on the first failure, naming the full dotted key (e.g.
    ``contacts.mu``)."""
    for path, (name, condition, message) in _walk(cfg, ""):
        ok, why = _holds(condition)
        if not ok:
            raise ConfigError(f"{path}{name}".rstrip(".") or "config", message + why)
