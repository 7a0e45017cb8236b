"""Shared fixtures: contact scenes and the hpp-centroidal-dynamics oracle."""

from __future__ import annotations

import numpy as np
import pytest
from oracles import FEET_P_ORACLE as FEET_P
from oracles import HANDS_P_ORACLE as HANDS_P

import cwslib


@pytest.fixture
def feet():
    """Four contacts at (+-0.1, +-0.05, 0), normal +z, mu 0.5, 4 edges (default tangent)."""
    return [cwslib.Contact(p, [0.0, 0.0, 1.0], 0.5) for p in FEET_P]


@pytest.fixture
def feet_and_hands():
    """The notes.md stance: four feet plus hands at (0.4, +-0.2, 1.0) with normal -x."""
    return [cwslib.Contact(p, [0.0, 0.0, 1.0], 0.5) for p in FEET_P] + [
        cwslib.Contact(p, [-1.0, 0.0, 0.0], 0.5) for p in HANDS_P
    ]


@pytest.fixture
def hpp():
    """The hpp_centroidal_dynamics module (preloaded with ctypes), or skip."""
    from oracles import require_hpp

    return require_hpp()


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)
