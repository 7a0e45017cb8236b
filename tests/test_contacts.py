"""Point contacts and friction cones (Eq. 3.1-3.3) and the second-order-cone bracket."""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracles import (
    FEET_P_ORACLE,
    cone_edges,
    minus_gravity_wrench,
    rotation_from_quaternion,
)

import cwslib

Z = [0.0, 0.0, 1.0]


def _tangential(e, n):
    return e - (e @ n) * n


@pytest.mark.parametrize("num_edges", [3, 4, 5, 8])
@pytest.mark.parametrize("mu", [0.0, 0.3, 1.0, 2.5])
def test_edges_unit_on_cone_and_start_at_tangent(num_edges, mu):
    rng = np.random.default_rng(num_edges * 100 + int(10 * mu))
    for _ in range(5):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        tangent = rng.normal(size=3)
        c = cwslib.Contact(rng.normal(size=3), n * rng.uniform(0.5, 3.0), mu, num_edges,
                           tangent=tangent)
        E = c.edges
        assert E.shape == (num_edges, 3)
        np.testing.assert_allclose(np.linalg.norm(E, axis=1), 1.0, atol=1e-12)
        angles = np.arctan2(np.linalg.norm(E - np.outer(E @ n, n), axis=1), E @ n)
        np.testing.assert_allclose(angles, math.atan(mu), atol=1e-9)
        if mu > 0:
            t1 = tangent - (tangent @ n) * n
            t1 /= np.linalg.norm(t1)
            t0 = _tangential(E[0], n)
            np.testing.assert_allclose(t0 / np.linalg.norm(t0), t1, atol=1e-9)
            # edge k at angle 2 pi k / N, counter-clockwise about n
            for k in range(num_edges):
                tk = _tangential(E[k], n)
                tk /= np.linalg.norm(tk)
                th = 2 * math.pi * k / num_edges
                np.testing.assert_allclose(tk, math.cos(th) * t1 + math.sin(th) * np.cross(n, t1),
                                           atol=1e-9)
        np.testing.assert_allclose(E, cone_edges(n, mu, num_edges, tangent), atol=1e-12)


@pytest.mark.parametrize(
    ("normal", "expected_t1"),
    [
        ([0, 0, 1.0], [1.0, 0, 0]),
        ([0, 0, -2.0], [1.0, 0, 0]),
        ([-1.0, 0, 0], [0, 1.0, 0]),
        ([1.0, 0.1, 0], [0, 1.0, 0]),  # near x: world y projected
        ([0, 1.0, 0], [1.0, 0, 0]),
    ],
)
def test_default_tangent_is_world_x_projected(normal, expected_t1):
    c = cwslib.Contact([0, 0, 0], normal, 0.5)
    n = np.asarray(normal) / np.linalg.norm(normal)
    t = np.asarray(expected_t1) - (np.asarray(expected_t1) @ n) * n
    t /= np.linalg.norm(t)
    t0 = _tangential(c.edges[0], n)
    np.testing.assert_allclose(t0 / np.linalg.norm(t0), t, atol=1e-12)


def test_transformed_contact_rotates_edges():
    rng = np.random.default_rng(3)
    c = cwslib.Contact([0.1, 0.2, 0.3], [0.2, -0.1, 1.0], 0.7, 5, tangent=[1.0, 2.0, 0.0])
    R = rotation_from_quaternion(rng.normal(size=4))
    x = rng.normal(size=3)
    d = c.transformed(R, x)
    np.testing.assert_allclose(d.position, R @ c.position + x, atol=1e-12)
    np.testing.assert_allclose(d.edges, c.edges @ R.T, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"mu": -0.1}, "mu"),
        ({"mu": float("nan")}, "mu"),
        ({"mu": float("inf")}, "mu"),
        ({"num_edges": 2}, "num_edges"),
        ({"num_edges": 0}, "num_edges"),
        ({"normal": [0.0, 0.0, 0.0]}, "normal"),
        ({"normal": [float("nan"), 0.0, 1.0]}, "normal"),
        ({"max_force": 0.0}, "max_force"),
        ({"max_force": -5.0}, "max_force"),
        ({"position": [0.0, float("inf"), 0.0]}, "position"),
        ({"tangent": [0.0, 0.0, 3.0]}, "tangent"),
    ],
)
def test_bad_input_raises_value_error_naming_the_field(kwargs, field):
    args = {"position": [0.0, 0.0, 0.0], "normal": Z, "mu": 0.5, "num_edges": 4}
    args.update(kwargs)
    with pytest.raises(ValueError, match=field):
        cwslib.Contact(**args)


# --------------------------------------------------------------------------------------------
# Linearizations of the second-order cone
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("num_edges", [3, 4, 8, 16])
def test_inscribed_and_circumscribed_pyramids(num_edges):
    mu = 0.6
    n = np.array([0.3, -0.2, 1.0])
    n /= np.linalg.norm(n)
    soc = cwslib.Contact([0.0, 0.0, 0.0], n, mu, num_edges=None, tangent=[1.0, 0.0, 0.0])
    inner = soc.linearized(num_edges)
    outer = soc.linearized(num_edges, circumscribed=True)
    for lin in (inner, outer):
        assert lin.num_edges == num_edges
        np.testing.assert_allclose(lin.position, soc.position)
        np.testing.assert_allclose(lin.normal, n, atol=1e-12)
    # inscribed: edges on the cone
    Ei = inner.edges
    np.testing.assert_allclose(np.linalg.norm(Ei - np.outer(Ei @ n, n), axis=1) / (Ei @ n), mu,
                               atol=1e-12)
    # circumscribed: each face (between consecutive edges) touches the cone
    Eo = outer.edges / (outer.edges @ n)[:, None]  # unit normal component
    mid = 0.5 * (Eo + np.roll(Eo, -1, axis=0))
    np.testing.assert_allclose(np.linalg.norm(mid - np.outer(mid @ n, n), axis=1), mu,
                               atol=1e-12)


def test_linearized_bounded_contact_keeps_cap_height():
    soc = cwslib.Contact([0.0, 0.0, 0.0], Z, 0.8, num_edges=None, max_force=200.0)
    height = 200.0 / math.sqrt(1 + 0.8**2)
    for lin in (soc.linearized(6), soc.linearized(6, circumscribed=True)):
        np.testing.assert_allclose(lin.max_force * lin.edges[:, 2], height, rtol=1e-12)


def _hand_scene(num_edges=None):
    """Feet (4-edge pyramids) and one hand on a wall; the hand may be a second-order cone."""
    feet = [cwslib.Contact(p, Z, 0.5) for p in FEET_P_ORACLE]
    hand = cwslib.Contact([0.4, 0.05, 1.0], [-1.0, 0.0, 0.0], 0.6, num_edges=num_edges)
    return feet, hand


@pytest.mark.parametrize(
    ("com", "extra"),
    [
        ((0.25, 0.0, 0.9), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
        ((0.3, 0.05, 0.8), (20.0, -15.0, 30.0, 2.0, -3.0, 4.0)),
        ((0.05, -0.02, 0.9), (-40.0, 10.0, 0.0, 0.0, 5.0, 8.0)),
    ],
)
def test_soc_margin_bracket_contains_finer_linearizations(com, extra):
    feet, hand = _hand_scene()
    com = np.array(com)
    w = minus_gravity_wrench(50.0, com) + np.array(extra)
    bracket = cwslib.cws_margin([*feet, hand], w, com)
    assert isinstance(bracket, cwslib.MarginBracket)
    assert bracket.lower <= bracket.upper
    assert bracket.num_edges in (8, 16, 32)
    m_in = cwslib.cws_margin([*feet, hand.linearized(64)], w, com)
    m_out = cwslib.cws_margin([*feet, hand.linearized(64, circumscribed=True)], w, com)
    # inscribed 64 contains the bracket's inscribed pyramid (same phase, num_edges | 64) and is
    # inside the cone, which is inside the bracket's circumscribed pyramid
    tol = 1e-7 * max(1.0, abs(bracket.upper))
    assert bracket.lower - tol <= m_in <= bracket.upper + tol
    assert m_in <= m_out + tol
    assert m_out >= bracket.lower - tol
    if m_in > 0:  # margins of nested sets are ordered for interior wrenches
        m_in8 = cwslib.cws_margin([*feet, hand.linearized(8)], w, com)
        assert m_in8 <= m_in + tol


def test_soc_margin_bracket_is_tight_and_hand_friction_matters():
    feet, hand = _hand_scene()
    com = np.array([0.25, 0.0, 0.9])
    w = minus_gravity_wrench(50.0, com)
    bracket = cwslib.cws_margin([*feet, hand], w, com)
    assert bracket.width > 0, "hand friction should bind for this CoM"
    assert bracket.width <= 1e-2 * abs(bracket.upper) or bracket.num_edges == 32
    # more friction at the hand (all edges) gives a larger margin: the bracket is not trivial
    wider = cwslib.Contact(hand.position, hand.normal, 0.9, num_edges=None)
    assert cwslib.cws_margin([*feet, wider], w, com).lower > bracket.upper
