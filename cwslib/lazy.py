"""Lazy package exports (PEP 562): a package's public names imported on first access.

A package ``__init__`` that re-exports its submodules' names eagerly makes importing any one
submodule load them all (e.g. a plot importing ``cwslib.grasp.examples`` for two constants
loaded cvxpy through ``cwslib/grasp/__init__.py``). With :func:`lazy_attributes` the
``__init__`` only lists where each name lives::

    _EXPORTS = {"Sphere": "cwslib.grasp.quadrics", ...}
    __getattr__, __dir__ = lazy_attributes(__name__, _EXPORTS, globals())
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, exports: Mapping[str, str], namespace: dict[str, Any]
                    ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` importing ``exports`` on first access.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (for the error message).
    exports : mapping of str to str
        Public name -> the module defining it.
    namespace : dict
        The package's ``globals()``: a name is cached there once imported.

    Returns
    -------
    (__getattr__, __dir__)
    """

    def getattr_(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def dir_() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return getattr_, dir_
