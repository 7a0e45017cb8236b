"""Range checks of the library's frozen settings dataclasses, one place per check.

Every settings dataclass of cwslib (``IKSettings``, ``RobotSpec``, ``Options`` ...) is the one
declaration of its settings: its fields and defaults are what the Hydra schema of each pipeline
is derived from (:func:`experiments.config.schema_of`), and its ``__post_init__`` holds its
range checks, written with the helpers here::

    def __post_init__(self) -> None:
        require(self, positive(self, "tol", "alpha"), at_least(self, 1, "max_iterations"))

A failed check raises :class:`SettingError` naming the field, so a pipeline reports the full
dotted key of the config (``ik.tol: must be > 0, got -1``) and the library user the field.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from cwslib.errors import CWSError

__all__ = ["Check", "SettingError", "at_least", "holds", "nonnegative", "one_of", "positive",
           "require"]

#: A check: (field name, condition, message shown when it does not hold). The condition is a
#: callable evaluated on its own (a bool is accepted too), so a malformed value (a list too
#: short to index, a ragged matrix) fails its own check with its key.
Check = tuple[str, Callable[[], object] | bool, str]


class SettingError(CWSError):
    """A setting is out of range; ``key`` is the field (dotted for nested settings)."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.detail = message
        super().__init__(f"{key}: {message}" if key else message)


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


def one_of(obj: Any, name: str, allowed: Iterable[Any]) -> list[Check]:
    """``name`` is one of ``allowed`` (the message lists them)."""
    allowed = tuple(allowed)
    value = getattr(obj, name)
    return [(name, lambda: value in allowed,
             f"must be one of {', '.join(map(str, allowed))}; got {value!r}")]


def holds(condition: Callable[[], object] | bool) -> tuple[bool, str]:
    """Whether a check's condition holds, and why not when evaluating it raised."""
    try:
        return bool(condition() if callable(condition) else condition), ""
    except Exception as exc:  # noqa: BLE001 - a malformed value fails its own check
        return False, f" ({type(exc).__name__}: {exc})"


def require(*groups: Iterable[Check]) -> None:
    """Evaluate every check of ``groups`` in order; raise :class:`SettingError` on the first
    that does not hold."""
    for group in groups:
        for name, condition, message in group:
            ok, why = holds(condition)
            if not ok:
                raise SettingError(name, message + why)
