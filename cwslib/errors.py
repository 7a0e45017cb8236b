"""Exceptions raised by cwslib, each naming the cause of a failure."""

from __future__ import annotations

__all__ = [
    "CWSError",
    "EmptyContactSetError",
    "DegenerateWrenchSetError",
    "UnboundedRegionError",
    "SolverError",
]


class CWSError(ValueError):
    """Base class of every error cwslib raises on bad input or a failed solve."""


class EmptyContactSetError(CWSError):
    """The contact set is empty, so the contact wrench set is {0}."""


class DegenerateWrenchSetError(CWSError):
    """The contact wrench set has no interior in the 6-D wrench space.

    Margins (Eq. 4.8) are then -inf everywhere except on the set itself, so cwslib refuses
    to return a number.
    """


class UnboundedRegionError(CWSError):
    """A region that must be bounded (e.g. the static support region) is unbounded."""


class SolverError(CWSError):
    """A numerical solver did not return a usable solution.

    Attributes
    ----------
    stage : str
        What was being solved (e.g. ``"sos_cws_margin_lower_bound"``).
    status : str
        The solver's own status string.
    """

    def __init__(self, stage: str, status: str, detail: str = "") -> None:
        self.stage = stage
        self.status = status
        msg = f"{stage}: solver status {status!r}"
        super().__init__(f"{msg}: {detail}" if detail else msg)
