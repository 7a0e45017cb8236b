"""Config validation (experiments/config.py): every check runs on its own, so a malformed value
is a ConfigError naming its key, never an IndexError or a crash of the whole checks() list; and
the posture configs convert to the library's specs by keyword, field for field."""

from __future__ import annotations

import dataclasses

import pytest

from cwslib.posture import PatchSpec, RobotContactSpec, RobotSpec, StonesSpec, TerrainSpec
from experiments.config import ConfigError, to_spec, validate
from experiments.cws import CwsConfig, Fig35Config
from experiments.posture_config import (
    APP_ONLY_FIELDS,
    ContactConfig,
    PatchConfig,
    RobotConfig,
    StonesConfig,
    TerrainConfig,
)
from experiments.walking import PlannerConfig
from experiments.walking import TerrainConfig as WalkingTerrainConfig


def _key(cfg) -> str:
    with pytest.raises(ConfigError) as info:
        validate(cfg)
    return info.value.key


@pytest.mark.parametrize(("cfg", "key"), [
    # indexing lower[k] along the normal's axis used to raise IndexError
    (PatchConfig(lower=[0.0, 0.0], upper=[1.0, 1.0, 0.0]), "lower"),
    (PatchConfig(lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0]), "lower"),
    (PatchConfig(lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0, 0.0], normal=[0.0, 1.0]), "normal"),
    (PatchConfig(lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0, 1.0]), "upper"),
    (PatchConfig(lower=[0.0, 0.0, 0.0], upper=[0.05, 1.0, 0.0]), "edge_margin"),
    (ContactConfig(frame="f", points=[[0.0, 0.0]]), "points"),
    (ContactConfig(frame="f", nominal_xy=[0.1]), "nominal_xy"),
    (RobotConfig(name="r", urdf="u", contacts={"a": ContactConfig(frame="f")},
                 mass_range=[1.0]), "mass_range"),
    (StonesConfig(centres=[[0.1]]), "centres"),
    (TerrainConfig(name="t", stance_scale=[1.0]), "stance_scale"),
    (Fig35Config(slice_axes=[0]), "slice_axes"),
    (PlannerConfig(Q_w=[[1.0, 0.0], [0.0]]), "Q_w"),  # ragged: np.shape raises ValueError
    (WalkingTerrainConfig(offsets=[[0.0]]), "offsets"),
])
def test_malformed_value_names_its_key(cfg, key: str):
    assert _key(cfg) == key


def test_nested_keys_are_dotted():
    terrain = TerrainConfig(name="table", hand=PatchConfig(lower=[0.0, 0.0], upper=[1.0, 1.0]))
    assert _key(terrain) == "hand.lower"
    cfg = CwsConfig()
    cfg.fig3_5.slice_axes = [1, 1]
    assert _key(cfg) == "fig3_5.slice_axes"


def test_a_check_that_raises_says_why():
    with pytest.raises(ConfigError, match=r"^Q_w: .*ValueError"):
        validate(PlannerConfig(Q_w=[[1.0, 0.0], [0.0]]))


def test_valid_configs_pass():
    validate(CwsConfig())
    validate(PatchConfig(lower=[0.4, -0.3, 0.8], upper=[0.9, 0.3, 0.8]))
    validate(PlannerConfig())


@pytest.mark.parametrize(("config_cls", "spec_cls"), [
    (ContactConfig, RobotContactSpec), (RobotConfig, RobotSpec), (StonesConfig, StonesSpec),
    (PatchConfig, PatchSpec), (TerrainConfig, TerrainSpec),
])
def test_every_config_field_reaches_the_spec(config_cls, spec_cls):
    """A config field the spec does not have would be dropped silently by to_spec."""
    config = {f.name for f in dataclasses.fields(config_cls)}
    spec = {f.name for f in dataclasses.fields(spec_cls)}
    assert config - APP_ONLY_FIELDS.get(config_cls.__name__, set()) <= spec


def test_spec_by_keyword():
    hand = PatchConfig(lower=[0.4, -0.3, 0.8], upper=[0.9, 0.3, 0.8], target=[0.6, 0.1, 0.8])
    cfg = TerrainConfig(name="table", hand=hand, stones=StonesConfig(centres=[[0.1, 0.2]]),
                        com_offset=[0.05, 0.0])
    spec = cfg.spec()
    assert spec == TerrainSpec(
        name="table", ground_mu=1.0, foot_region=None, reach=0.6,
        stones=StonesSpec(centres=((0.1, 0.2),)),
        hand=PatchSpec(lower=(0.4, -0.3, 0.8), upper=(0.9, 0.3, 0.8), target=(0.6, 0.1, 0.8)),
        stance_scale=(1.0, 1.0), com_offset=(0.05, 0.0))
    robot = RobotConfig(name="r", urdf="u", contacts={"a": ContactConfig(frame="f")},
                        joint_limits={"j": [-1.0, 1.0]}, min_distance=[["a", "b", 1]])
    rspec = robot.spec()
    assert rspec.contacts == {"a": RobotContactSpec(frame="f")}
    assert rspec.joint_limits == {"j": (-1.0, 1.0)}
    assert rspec.min_distance == (("a", "b", 1.0),)
    assert to_spec(StonesSpec, object(), height=0.2) == StonesSpec(height=0.2)
