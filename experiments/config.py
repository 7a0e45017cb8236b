"""Structured Hydra configs derived from the library's settings dataclasses, and their validation.

Each setting is declared once, in cwslib: a (frozen) settings dataclass whose fields carry the
defaults and whose ``__post_init__`` holds the range checks (:mod:`cwslib.settings`).
:func:`schema_of` derives from it the mutable dataclass Hydra's ConfigStore needs (tuples as
lists, nested settings as their schemas, the same defaults), so OmegaConf rejects unknown keys
and wrong types while composing; :func:`validate` turns the composed config back into the
library's dataclasses by keyword, naming the full dotted key of a failed check
(``ik.tol: must be > 0``). A pipeline's own config is a dataclass of the same kind (its fields
typed with the library's settings); settings only a pipeline has keep a ``checks()`` method,
run by the same :func:`validate`.
"""

from __future__ import annotations

import dataclasses
import functools
import sys
import types
import typing
from collections.abc import Iterator
from typing import Any, Union, get_args, get_origin, get_type_hints

import numpy as np
from omegaconf import MISSING

from cwslib.settings import Check, SettingError, at_least, holds, nonnegative, positive

__all__ = ["ConfigError", "Check", "validate", "schema_of", "positive_definite",
           "positive", "nonnegative", "at_least"]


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


# ----------------------------------------------------------------------------- schemas
_PRIMITIVES = (int, float, bool, str)
_SEP = "__"  # a schema's name: <qualname>__<module with dots as __> (module names never hold __)


def _schema_name(cls: type) -> str:
    module = cls.__module__
    if module == "__main__":  # a pipeline run as `python -m experiments.<p>`: its import name
        spec = getattr(sys.modules["__main__"], "__spec__", None)
        module = spec.name if spec is not None else module
    return f"{cls.__qualname__}{_SEP}{module.replace('.', _SEP)}"


def _schema_type(tp: Any) -> Any:
    """The OmegaConf-typed annotation for a settings annotation ``tp``."""
    if tp in _PRIMITIVES or tp is Any:
        return tp
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return schema_of(tp)
    origin, args = get_origin(tp), get_args(tp)
    if origin in (Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        optional = len(inner) < len(args)
        if len(inner) == 1:
            base = _schema_type(inner[0])
        elif set(inner) <= {int, float}:
            base = float
        else:
            return Any
        return base | None if optional else base
    if origin in (tuple, list) or origin is typing.Sequence:
        elems = [a for a in args if a is not Ellipsis]
        elem = _schema_type(elems[0]) if elems and all(a == elems[0] for a in elems) else Any
        return list[elem]
    if origin is dict:
        return dict[str, _schema_type(args[1]) if len(args) == 2 else Any]
    if origin is typing.Literal:
        return type(args[0]) if args and all(type(a) is type(args[0]) for a in args) else Any
    return Any


def _schema_value(value: Any) -> Any:
    """A settings default as the schema holds it (tuples and arrays as lists, settings as
    their schema instances)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        schema = schema_of(type(value))
        return schema(**{f.name: _schema_value(getattr(value, f.name))
                         for f in dataclasses.fields(value) if f.init})
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [_schema_value(v) for v in value]
    if isinstance(value, dict):
        return {k: _schema_value(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def _schema_field(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        value = _schema_value(f.default)
        if isinstance(value, list | dict) or dataclasses.is_dataclass(value):
            return dataclasses.field(default_factory=lambda v=f.default: _schema_value(v))
        return dataclasses.field(default=value)
    if f.default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=lambda fac=f.default_factory:
                                 _schema_value(fac()))
    return dataclasses.field(default=MISSING)


@functools.cache
def schema_of(settings_cls: type) -> type:
    """The structured-config schema of a settings dataclass: the same fields and defaults as a
    mutable dataclass OmegaConf accepts (tuples and arrays as lists, nested settings as their
    schemas, ``int | float`` as float). :func:`validate` converts an instance back.

    The class is registered in this module under ``<qualname>__<module>`` so pickled configs
    (joblib, submitit) find it again in another process.
    """
    hints = get_type_hints(settings_cls)
    spec = [(f.name, _schema_type(hints[f.name]), _schema_field(f))
            for f in dataclasses.fields(settings_cls) if f.init]
    name = _schema_name(settings_cls)
    cls = dataclasses.make_dataclass(name, spec, namespace={"__doc__": settings_cls.__doc__})
    cls.__module__ = __name__
    cls.__settings_class__ = settings_cls
    setattr(sys.modules[__name__], name, cls)
    return cls


def __getattr__(name: str) -> type:
    """Re-create a schema by its registered name (an unpickling process)."""
    parts = name.split(_SEP)
    if len(parts) >= 2 and all(parts):
        import importlib

        try:
            obj: Any = importlib.import_module(".".join(parts[1:]))
            for attr in parts[0].split("."):
                obj = getattr(obj, attr)
        except (ImportError, AttributeError, TypeError):
            obj = None
        if isinstance(obj, type) and dataclasses.is_dataclass(obj):
            return schema_of(obj)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _from_schema(value: Any, tp: Any, path: str) -> Any:
    """``value`` (as composed) converted to the settings annotation ``tp``."""
    if getattr(type(value), "__settings_class__", None) is not None:
        return _settings(value, path)
    origin, args = get_origin(tp), get_args(tp)
    if origin in (Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        if value is None:
            return None
        tp = inner[0] if len(inner) == 1 else Any
        origin, args = get_origin(tp), get_args(tp)
    if isinstance(value, list | tuple):
        elems = [a for a in args if a is not Ellipsis]
        items = [_from_schema(v, elems[min(i, len(elems) - 1)] if elems else Any, f"{path}{i}.")
                 for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if isinstance(value, dict):
        vt = args[1] if origin is dict and len(args) == 2 else Any
        return {k: _from_schema(v, vt, f"{path}{k}.") for k, v in value.items()}
    return value


def _settings(obj: Any, path: str) -> Any:
    cls = type(obj).__settings_class__
    hints = get_type_hints(cls)
    kwargs = {f.name: _from_schema(getattr(obj, f.name), hints[f.name], f"{path}{f.name}.")
              for f in dataclasses.fields(cls) if f.init}
    try:
        return cls(**kwargs)
    except SettingError as exc:
        raise ConfigError(f"{path}{exc.key}".rstrip(".") or "config", exc.detail) from exc
    except (ValueError, TypeError) as exc:
        raise ConfigError(path.rstrip(".") or "config", str(exc)) from exc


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
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            yield from _walk(v, f"{path}{i}.")


def validate(cfg: Any) -> Any:
    """The composed config (``OmegaConf.to_object``) as the library's settings dataclasses
    (by keyword: every ``__post_init__`` check runs), then every pipeline ``checks()`` in the
    tree, each on its own. Returns the resolved config; a failure raises
    :class:`ConfigError` naming the full dotted key (e.g. ``ik.tol``, ``contacts.mu``)."""
    out = _from_schema(cfg, Any, "")
    if dataclasses.is_dataclass(out) and getattr(type(cfg), "__settings_class__", None) is None:
        out = _resolve_fields(out, "")
    for path, (name, condition, message) in _walk(out, ""):
        ok, why = holds(condition)
        if not ok:
            raise ConfigError(f"{path}{name}".rstrip(".") or "config", message + why)
    return out


def _resolve_fields(obj: Any, path: str) -> Any:
    """Convert, in place, the schema instances held by a pipeline's own (mutable) config."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value) and getattr(type(value), "__settings_class__",
                                                        None) is None:
            _resolve_fields(value, f"{path}{f.name}.")
        else:
            setattr(obj, f.name, _from_schema(value, Any, f"{path}{f.name}."))
    return obj
