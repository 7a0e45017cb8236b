"""Failures of the walls trajectory, with the knot and contact to blame."""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from cwslib.errors import CWSError

__all__ = ["WallsInfeasibleError", "diagnose"]

#: What a violated constraint kind means (see :meth:`Transcription.constrain`).
_MEANING = {
    "on": "does not reach its surface",
    "region": "cannot stay inside its region of the surface",
    "stay": "cannot stay fixed during its stance",
    "flat": "cannot lie flat on its surface",
    "approach": "cannot point into its surface",
    "clear": "cannot clear its surface while in the air",
    "wall": "cannot stay clear of the walls",
    "feet": "cannot keep the feet apart",
    "upright": "cannot stay upright",
    "wrench": "the contact forces cannot produce the wrench the motion needs",
    "static": "no static equilibrium at the first knot",
    "cert": "the SOS certificate of the margin cannot be satisfied",
}


class _Tagged(Protocol):
    meta: list[tuple[str, str, int]]

    def constraint_slices(self) -> list[slice]: ...


class WallsInfeasibleError(CWSError):
    """An NLP phase ended with violated constraints.

    Attributes
    ----------
    phase, status : str
        Phase (``initial`` / ``optimized``) and IPOPT's return status.
    detail : str
        The worst violated constraint, naming its knot and contact.
    """

    def __init__(self, phase: str, status: str, detail: str) -> None:
        self.phase, self.status, self.detail = phase, status, detail
        super().__init__(f"{phase}: {detail} (IPOPT: {status})")


def diagnose(tr: _Tagged, violation: NDArray[np.float64]) -> str:
    """Describe the constraint block with the largest violation (``max(lbg - g, g - ubg)``):
    kind, contact and knot, e.g. ``"contact left_hand does not reach its surface at knot 0
    (violation 0.41)"``. Blocks are taken in order, so ties name the earliest knot."""
    worst, where = -1.0, None
    for (kind, contact, knot), sl in zip(tr.meta, tr.constraint_slices(), strict=True):
        v = float(np.max(violation[sl], initial=0.0))
        if v > worst * (1 + 1e-9) + 1e-12:
            worst, where = v, (kind, contact, knot)
    if where is None:
        return "no constraint is violated"
    kind, contact, knot = where
    what = _MEANING.get(kind, f"constraint {kind!r} is violated")
    noun = "frame" if kind in ("wall", "upright", "feet") else "contact"
    subject = f"{noun} {contact} " if contact else ""
    at = f" at knot {knot}" if knot >= 0 else ""
    return f"{subject}{what}{at} (violation {worst:.3g})"
