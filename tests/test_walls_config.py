"""The walls settings (cwslib.walls): declared once in the library, composed by Hydra into those
dataclasses, and a bad value is a config error naming its key before any solve."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import hydra_config, hydra_config_error

from cwslib.walls import (
    ContactSpec,
    SolverOptions,
    WallsContact,
    WallsGeometry,
    WallsRobot,
    Weights,
)
from experiments.config import validate


def test_composed_config_is_the_library_settings():
    cfg = validate(hydra_config("walls", "profile=quick"))
    assert isinstance(cfg.robot, WallsRobot)
    assert all(isinstance(c, WallsContact) for c in cfg.robot.contacts.values())
    assert isinstance(cfg.scene, WallsGeometry)
    assert isinstance(cfg.nlp, SolverOptions)
    assert isinstance(cfg.weights, Weights)
    # the committed results' values where the library default differs (conf/walls)
    assert cfg.nlp.max_cpu_time == 1200.0 and SolverOptions().max_cpu_time == 600.0
    assert cfg.nlp.max_iter == 300
    assert validate(hydra_config("walls")).nlp.max_iter == 1000
    assert cfg.robot.foot_separation == ("left_sole_link", "right_sole_link", 0.18)


@pytest.mark.parametrize(("override", "key", "words"), [
    ("sequence.num_knots=3", "sequence.num_knots", ("3 knots", "right_foot [3, 4]")),
    ("nlp.duration=[-2,-1]", "nlp.duration", ("[-2.0, -1.0]",)),
    ("nlp.dt=[0.3,0.2]", "nlp.dt", ("0 < min <= max",)),
    ("robot.urdf=nope", "robot.urdf", ("nope",)),
    ("robot.contacts.left_hand.mu=-1", "robot.contacts.left_hand.mu", (">= 0",)),
    ("robot.contacts.left_hand.surface=roof", "robot.contacts.left_hand.surface",
     ("left_wall",)),
    ("robot.hands=[nope]", "robot.hands", ("left_hand",)),
    ("scene.x=[2,1]", "scene.x", ("[2.0, 1.0]",)),
    ("weights.margin=-1", "weights.margin", (">= 0",)),
    ("sequence.stances.left_foot=[[0,1]]", "sequence.stances", ("knots [2]",)),
])
def test_bad_value_names_the_key(override: str, key: str, words: tuple[str, ...]):
    err = hydra_config_error("walls", "profile=quick", override)
    assert err.key == key, str(err)
    for w in words:
        assert w in str(err), str(err)
    assert "np.float64" not in str(err)


def test_contact_spec_is_a_contact_with_stances_keyword_only():
    c = WallsContact(frame="f", surface="left_wall", points=((0.0, 0.0, -0.15),), mu=1.0,
                     num_edges=3, max_force=400.0, approach=(0.0, 0.0, -1.0), approach_cos=0.9)
    spec = ContactSpec.of("hand", c, ((0, 1), (3, 4)))
    for f in dataclasses.fields(WallsContact):
        if f.name not in ("points", "approach"):
            assert getattr(spec, f.name) == getattr(c, f.name)
    assert spec.points.shape == (1, 3) and np.allclose(spec.approach, c.approach)
    assert spec.regions == (None, None) and spec.stance_at(2) is None
    with pytest.raises(TypeError):
        ContactSpec("hand", "f", "ground")  # type: ignore[misc]
    with pytest.raises(ValueError, match="separated"):
        ContactSpec.of("hand", c, ((0, 1), (2, 3)))


def test_geometry_placed_by_the_hands_reach():
    g = WallsGeometry(x=(-0.5, 1.5))
    assert g.placed(0.6234).inner_y == pytest.approx(0.57)
    assert WallsGeometry(inner_y=0.8).placed(0.6).inner_y == 0.8
