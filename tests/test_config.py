"""Config validation (experiments/config.py): every check runs on its own, so a malformed value
is a ConfigError naming its key, never an IndexError or a crash of the whole checks() list; and
the posture schema derives from the library's specs (cwslib.robots.RobotSpec,
cwslib.posture.TerrainSpec ...), which validate returns by keyword, field for field."""

from __future__ import annotations

import dataclasses

import pytest

from cwslib.posture import PatchSpec, RobotContactSpec, RobotSpec, StonesSpec, TerrainSpec
from cwslib.settings import SettingError
from experiments.config import ConfigError, schema_of, validate
from experiments.cws import CwsConfig, Fig35Config
from experiments.posture_config import PostureRobot
from experiments.walking import PlannerConfig
from experiments.walking import TerrainConfig as WalkingTerrainConfig


def _schema(cls: type, **values):
    """An instance of the Hydra schema of ``cls`` (what composing ``conf/`` gives)."""
    return schema_of(cls)(**values)


def _contact(**values):
    return _schema(RobotContactSpec, frame="f", **values)


def _key(cfg) -> str:
    with pytest.raises(ConfigError) as info:
        validate(cfg)
    return info.value.key


@pytest.mark.parametrize(("cfg", "key"), [
    # indexing lower[k] along the normal's axis used to raise IndexError
    (_schema(PatchSpec, lower=[0.0, 0.0], upper=[1.0, 1.0, 0.0]), "lower"),
    (_schema(PatchSpec, lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0]), "lower"),
    (_schema(PatchSpec, lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0, 0.0], normal=[0.0, 1.0]),
     "normal"),
    (_schema(PatchSpec, lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0, 1.0]), "upper"),
    (_schema(PatchSpec, lower=[0.0, 0.0, 0.0], upper=[0.05, 1.0, 0.0]), "edge_margin"),
    (_schema(PatchSpec, lower=[0.0, 0.0, 0.0], upper=[1.0, 1.0, 0.0], mu=-0.1), "mu"),
    (_contact(points=[[0.0, 0.0]]), "points"),
    (_contact(nominal_xy=[0.1]), "nominal_xy"),
    (_contact(role="arm"), "role"),
    (_schema(RobotSpec, name="r", urdf="u", contacts={"a": _contact()}, mass_range=[1.0]),
     "mass_range"),
    (_schema(StonesSpec, centres=[[0.1]]), "centres"),
    (_schema(TerrainSpec, name="t", stance_scale=[1.0]), "stance_scale"),
    (_schema(TerrainSpec, name="t", ground_mu=-1.0), "ground_mu"),
    (Fig35Config(slice_axes=[0]), "slice_axes"),
    (PlannerConfig(Q_w=[[1.0, 0.0], [0.0]]), "Q_w"),  # ragged: np.shape raises ValueError
    (WalkingTerrainConfig(offsets=[[0.0]]), "offsets"),
])
def test_malformed_value_names_its_key(cfg, key: str):
    assert _key(cfg) == key


def test_nested_keys_are_dotted():
    terrain = _schema(TerrainSpec, name="table",
                      hand=_schema(PatchSpec, lower=[0.0, 0.0], upper=[1.0, 1.0]))
    assert _key(terrain) == "hand.lower"
    robot = _schema(RobotSpec, name="r", urdf="u",
                    contacts={"a": _contact(), "b": _contact(points=[[0.0]])})
    assert _key(robot) == "contacts.b.points"
    cfg = CwsConfig()
    cfg.fig3_5.slice_axes = [1, 1]
    assert _key(cfg) == "fig3_5.slice_axes"


def test_a_check_that_raises_says_why():
    with pytest.raises(ConfigError, match=r"^Q_w: .*ValueError"):
        validate(PlannerConfig(Q_w=[[1.0, 0.0], [0.0]]))


def test_valid_configs_pass():
    validate(CwsConfig())
    patch = validate(_schema(PatchSpec, lower=[0.4, -0.3, 0.8], upper=[0.9, 0.3, 0.8]))
    assert patch == PatchSpec(lower=(0.4, -0.3, 0.8), upper=(0.9, 0.3, 0.8))
    validate(PlannerConfig())


def test_the_library_spec_checks_without_hydra():
    """The range checks are the spec's own (one place): a library user gets them too."""
    with pytest.raises(SettingError) as info:
        PatchSpec(lower=(0.0, 0.0, 0.0), upper=(1.0, 1.0, 0.0), mu=-0.5)
    assert info.value.key == "mu"
    with pytest.raises(SettingError) as info:
        RobotSpec(name="r", urdf="u", contacts={"a": RobotContactSpec(frame="f")},
                  srdf="s.srdf")
    assert info.value.key == "reference"


@pytest.mark.parametrize("spec_cls", [RobotContactSpec, RobotSpec, StonesSpec, PatchSpec,
                                      TerrainSpec])
def test_the_schema_is_the_spec(spec_cls):
    """The Hydra schema has the spec's fields and defaults (declared once, in cwslib)."""
    schema = schema_of(spec_cls)
    assert [f.name for f in dataclasses.fields(schema)] == [
        f.name for f in dataclasses.fields(spec_cls)]
    for f in dataclasses.fields(spec_cls):
        if f.default is None or isinstance(f.default, int | float | str):
            assert getattr(schema, f.name) == f.default, f.name


def test_the_posture_robot_adds_only_the_sim_boxes():
    """The pipeline's robot is the library's RobotSpec plus the app-only pybullet boxes."""
    own = {f.name for f in dataclasses.fields(PostureRobot)}
    assert own - {f.name for f in dataclasses.fields(RobotSpec)} == {"sim_boxes"}
    assert issubclass(PostureRobot, RobotSpec)


def test_validate_returns_the_specs():
    hand = _schema(PatchSpec, lower=[0.4, -0.3, 0.8], upper=[0.9, 0.3, 0.8],
                   target=[0.6, 0.1, 0.8])
    cfg = _schema(TerrainSpec, name="table", hand=hand,
                  stones=_schema(StonesSpec, centres=[[0.1, 0.2]]), com_offset=[0.05, 0.0])
    assert validate(cfg) == TerrainSpec(
        name="table", ground_mu=1.0, foot_region=None, reach=0.6,
        stones=StonesSpec(centres=((0.1, 0.2),)),
        hand=PatchSpec(lower=(0.4, -0.3, 0.8), upper=(0.9, 0.3, 0.8), target=(0.6, 0.1, 0.8)),
        stance_scale=(1.0, 1.0), com_offset=(0.05, 0.0))
    robot = _schema(RobotSpec, name="r", urdf="u", contacts={"a": _contact()},
                    joint_limits={"j": [-1.0, 1.0]}, min_distance=[["a", "b", 1.0]])
    rspec = validate(robot)
    assert rspec.contacts == {"a": RobotContactSpec(frame="f")}
    assert rspec.joint_limits == {"j": (-1.0, 1.0)}
    assert rspec.min_distance == (("a", "b", 1.0),)


def test_posture_config_resolves_to_the_library_specs():
    """conf/posture composes into RobotSpec / TerrainSpec; a bad value names its dotted key."""
    from conftest import hydra_config, hydra_config_error

    cfg = validate(hydra_config("posture", "robot@quadruped.robot=go1",
                                "terrain@quadruped.terrain=flat"))
    assert isinstance(cfg.humanoid.robot, RobotSpec)
    assert isinstance(cfg.humanoid.terrain.hand, PatchSpec)
    assert cfg.quadruped.terrain.stance_scale == (0.57, 0.44)
    assert cfg.humanoid.robot.sim_boxes["leg_left_6_link"].size == [0.2, 0.12, 0.01]
    err = hydra_config_error("posture", "humanoid.terrain.hand.mu=-1")
    assert err.key == "humanoid.terrain.hand.mu"
    err = hydra_config_error("posture", "humanoid.robot.contacts.left_hand.max_force=0")
    assert err.key == "humanoid.robot.contacts.left_hand.max_force"
