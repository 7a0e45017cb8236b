"""Shared pieces of the structured Hydra configs: validation that names the offending key.

Every pipeline's config is a tree of dataclasses registered in Hydra's ConfigStore, so
OmegaConf rejects unknown keys and wrong types while composing. Range checks live in each
dataclass's ``checks()`` and run through :func:`validate` before any solve.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np

__all__ = ["ConfigError", "Check", "validate", "positive_definite"]

#: A check: (field name, condition holds, message shown when it does not).
Check = tuple[str, bool, str]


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


def _walk(obj: Any, path: str) -> Iterator[tuple[str, Check]]:
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            yield from _walk(getattr(obj, f.name), f"{path}{f.name}.")
        checks = getattr(obj, "checks", None)
        if callable(checks):
            for check in checks():
                yield path, check
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _walk(v, f"{path}{k}.")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _walk(v, f"{path}{i}.")


def validate(cfg: Any) -> None:
    """Run every ``checks()`` in the dataclass tree; raise :class:`ConfigError` on the first
    failure, naming the full dotted key (e.g. ``contacts.mu``)."""
    for path, (name, ok, message) in _walk(cfg, ""):
        if not ok:
            raise ConfigError(f"{path}{name}", message)
