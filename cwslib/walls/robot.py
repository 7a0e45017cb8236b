"""The whole-body robot of the walls trajectory: pinocchio model, nominal posture, casadi maps.

:class:`WholeBody` holds a free-flyer pinocchio model and builds, from the public
:class:`cwslib.robots.CasadiKinematics`, the small casadi Functions the trajectory NLP calls
at every knot: ``knot_kinematics(q, v) -> (r, h_G, R, p)`` (CoM Eq. 5.53, centroidal momentum
Eq. 5.54, placements of the frames the constraints need, Eq. 5.56) and ``integrate`` (Eq. 5.51,
:func:`cwslib.walls.integration.configuration_integrator`). Numeric twins use pinocchio
(``centerOfMass``, ``computeCentroidalMomentum``, ``framesForwardKinematics``) for the
independent checks.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.robots import CasadiKinematics, has_free_flyer, load_robot, robot_data_dir
from cwslib.settings import require
from cwslib.walls.integration import configuration_integrator
from cwslib.walls.scene import WallsContact

__all__ = ["WallsRobot", "WholeBody", "hand_reach", "match_joints", "nominal_configuration"]


def match_joints(model: pin.Model, pattern: str) -> list[int]:
    """Joint indices (``model.names``) fully matching a regular expression.

    Raises
    ------
    ValueError
        When nothing matches.
    """
    ids = [j for j in range(1, model.njoints) if re.fullmatch(pattern, model.names[j])]
    if not ids:
        raise ValueError(f"no joint of {model.name!r} matches {pattern!r}")
    return ids


def nominal_configuration(
    model: pin.Model,
    srdf: str | None = None,
    reference: str | None = None,
    joints: Mapping[str, float] | None = None,
) -> NDArray[np.float64]:
    """The SRDF reference posture (neutral without one), then ``joints`` (regex -> value)."""
    q = np.asarray(pin.neutral(model), dtype=float)
    if srdf is not None:
        path = srdf if srdf.startswith("/") else str(robot_data_dir() / srdf)
        pin.loadReferenceConfigurations(model, path, False)
        if reference not in model.referenceConfigurations:
            raise ValueError(f"posture {reference!r} not in {srdf}")
        q = np.asarray(model.referenceConfigurations[reference], dtype=float).copy()
    for pattern, value in (joints or {}).items():
        for j in match_joints(model, pattern):
            q[model.joints[j].idx_q] = float(value)
    return q


@dataclass(frozen=True, kw_only=True)
class WallsRobot:
    """A robot of the walls trajectory, as data (config ``robot``, ``conf/walls/robot/*.yaml``).

    Attributes
    ----------
    name : str
    urdf : str
        :func:`cwslib.robots.load_robot` name or URDF path (loaded with a free flyer).
    srdf, reference : str, optional
        Nominal posture from an SRDF reference configuration (given together).
    joints : dict of str to float
        Nominal posture over the reference: joint regular expression -> value.
    reach_joints : dict of str to float
        The posture whose hands' lateral reach sets the walls' distance
        (:attr:`cwslib.walls.WallsGeometry.inner_y` ``None``, :func:`hand_reach`).
    locked : tuple of str
        Joints (regular expressions) held at the nominal posture.
    knees : str, optional
        Regular expression of the knee joints: ``knee_min`` (rad) at every knot,
        ``knee_min_first`` at the first.
    contacts : dict of str to WallsContact
        Contacts by name (the contact sequence refers to them).
    hands : tuple of str
        The contacts whose reach places the walls.
    wall_clearance : dict of str to float
        Frames kept this far inside the wall faces at every knot (m).
    foot_separation : (str, str, float), optional
        ``y(left) - y(right) >= d`` for two frames.
    upright : dict of str to float
        Frames whose z axis stays within this angle (deg) of the vertical.
    sim_boxes : dict of str to (sx, sy, sz, x, y, z)
        pybullet collision boxes replacing link meshes (the replay check).
    mass_range : (float, float), optional
        Expected total mass (kg): a wrong URDF fails before any solve.
    """

    name: str
    urdf: str
    srdf: str | None = None
    reference: str | None = None
    joints: dict[str, float] = field(default_factory=dict)
    reach_joints: dict[str, float] = field(default_factory=dict)
    locked: tuple[str, ...] = ()
    knees: str | None = None
    knee_min: float = 0.0
    knee_min_first: float = 0.0
    contacts: dict[str, WallsContact] = field(default_factory=dict)
    hands: tuple[str, ...] = ()
    wall_clearance: dict[str, float] = field(default_factory=dict)
    foot_separation: tuple[str, str, float] | None = None
    upright: dict[str, float] = field(default_factory=dict)
    sim_boxes: dict[str, tuple[float, ...]] = field(default_factory=dict)
    mass_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        sep, boxes = self.foot_separation, self.sim_boxes
        require([
            ("contacts", any(c.surface == "ground" for c in self.contacts.values()),
             "at least one ground contact"),
            ("hands", all(h in self.contacts for h in self.hands),
             f"names of contacts ({', '.join(self.contacts)}), got {list(self.hands)}"),
            ("reference", (self.srdf is None) == (self.reference is None),
             "give srdf and reference together"),
            ("foot_separation", lambda: sep is None or (len(sep) == 3 and float(sep[2]) >= 0),
             f"[left frame, right frame, distance >= 0] or null, got {sep}"),
            ("sim_boxes", lambda: all(len(v) == 6 and min(v[:3]) > 0 for v in boxes.values()),
             "link -> [sx, sy, sz, x, y, z] with positive sizes"),
            ("mass_range", lambda: self.mass_range is None or len(self.mass_range) == 2,
             f"[min, max] or null, got {self.mass_range}"),
        ])

    @property
    def frames(self) -> tuple[str, ...]:
        """The frames the constraints use: contacts, wall clearances, upright, feet apart."""
        out = [c.frame for c in self.contacts.values()] + list(self.wall_clearance)
        out += list(self.upright)
        if self.foot_separation is not None:
            out += [str(self.foot_separation[0]), str(self.foot_separation[1])]
        return tuple(dict.fromkeys(out))


@dataclass
class WholeBody:
    """A free-flyer robot with its nominal posture and the frames the NLP needs.

    Parameters
    ----------
    model : pinocchio.Model
        Free-flyer model (``q = [xyz, quaternion xyzw, joints]``).
    q_nominal : ndarray, shape (nq,)
        Posture regularization target and initial guess.
    frames : sequence of str
        Frames whose placements :meth:`knot_function` returns (contacts, clearances).
    locked : sequence of str
        Regular expressions of joints held at :attr:`q_nominal` (grippers, head).
    """

    model: pin.Model
    q_nominal: NDArray[np.float64]
    frames: tuple[str, ...]
    locked: tuple[str, ...] = ()
    _kin: CasadiKinematics | None = field(default=None, repr=False)
    _fn: dict[str, ca.Function] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if not has_free_flyer(self.model):
            raise ValueError("the walls trajectory needs a free-flyer model")
        self.q_nominal = np.asarray(self.q_nominal, dtype=float).reshape(self.model.nq)
        self.frames = tuple(dict.fromkeys(self.frames))
        for f in self.frames:
            if not self.model.existFrame(f):
                raise ValueError(f"no frame {f!r} in model {self.model.name!r}")

    @classmethod
    def from_urdf(
        cls,
        urdf: str,
        frames: Sequence[str],
        srdf: str | None = None,
        reference: str | None = None,
        joints: Mapping[str, float] | None = None,
        locked: Sequence[str] = (),
    ) -> WholeBody:
        """Load a robot (registry name or URDF path, free-flyer) with its nominal posture."""
        model = load_robot(urdf, floating_base=True)
        q = nominal_configuration(model, srdf, reference, joints)
        return cls(model, q, tuple(frames), tuple(locked))

    @classmethod
    def from_spec(cls, spec: WallsRobot) -> WholeBody:
        """The robot of ``spec`` with its nominal posture and :attr:`WallsRobot.frames`.

        Raises
        ------
        ValueError
            When its mass is outside ``spec.mass_range``.
        """
        body = cls.from_urdf(spec.urdf, spec.frames, spec.srdf, spec.reference,
                             dict(spec.joints), spec.locked)
        if spec.mass_range is not None:
            lo, hi = spec.mass_range
            if not lo <= body.mass <= hi:
                raise ValueError(f"robot mass {body.mass:.2f} kg outside "
                                 f"robot.mass_range [{lo}, {hi}]")
        return body

    # ------------------------------------------------------------------ sizes, bounds
    @property
    def nq(self) -> int:
        """Configuration size."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Velocity size."""
        return int(self.model.nv)

    @property
    def mass(self) -> float:
        """Total mass (kg)."""
        return float(pin.computeTotalMass(self.model))

    @property
    def kinematics(self) -> CasadiKinematics:
        """casadi kinematics of :attr:`model` (built once)."""
        if self._kin is None:
            self._kin = CasadiKinematics(self.model)
        return self._kin

    def joint_q_index(self, pattern: str) -> list[int]:
        """Configuration indices of the joints matching ``pattern``."""
        return [int(self.model.joints[j].idx_q) for j in match_joints(self.model, pattern)]

    def locked_v_mask(self) -> NDArray[np.bool_]:
        """Velocity entries held at zero (locked joints)."""
        mask = np.zeros(self.nv, dtype=bool)
        for pattern in self.locked:
            for j in match_joints(self.model, pattern):
                mask[self.model.joints[j].idx_v] = True
        return mask

    def position_bounds(self, base_range: float = 10.0) -> tuple[NDArray, NDArray]:
        """Joint limits of the model; free-flyer translation within ``+-base_range``,
        quaternion entries in ``[-1.01, 1.01]``; locked joints fixed at the nominal posture."""
        lo = np.array(self.model.lowerPositionLimit, dtype=float)
        hi = np.array(self.model.upperPositionLimit, dtype=float)
        lo[:3], hi[:3] = -base_range, base_range
        lo[3:7], hi[3:7] = -1.01, 1.01  # off +-1: the identity's w = 1 is not on a bound
        for pattern in self.locked:
            for k in self.joint_q_index(pattern):
                lo[k] = hi[k] = self.q_nominal[k]
        return lo, hi

    # ------------------------------------------------------------------ casadi functions
    def knot_function(self) -> ca.Function:
        """``knot_kinematics(q, v) -> (r, h, R, p)``: CoM (Eq. 5.53), centroidal momentum
        ``[m rdot; k_G]`` (Eq. 5.54) and the placements of :attr:`frames` (``R`` 3 x 3F,
        ``p`` 3 x F; Eq. 5.56)."""
        if "knot" not in self._fn:
            kin = self.kinematics
            q = kin.q
            v = ca.SX.sym("v", self.nv)
            h = ca.mtimes(kin.centroidal_momentum_matrix_expr(), v)
            pls = [kin.frame_placement_expr(f) for f in self.frames]
            R = ca.horzcat(*[pl[0] for pl in pls])
            p = ca.horzcat(*[pl[1] for pl in pls])
            com = kin.com()(q)
            self._fn["knot"] = ca.Function(
                "knot_kinematics", [q, v], [com, h, R, p], ["q", "v"], ["r", "h", "R", "p"]
            )
        return self._fn["knot"]

    def integrator(self) -> ca.Function:
        """``integrate(q, dv) -> q (+) dv`` (Eq. 5.51)."""
        if "integrate" not in self._fn:
            self._fn["integrate"] = configuration_integrator(self.model)
        return self._fn["integrate"]

    # ------------------------------------------------------------------ numeric (pinocchio)
    def com(self, q: ArrayLike) -> NDArray[np.float64]:
        """CoM by ``pinocchio.centerOfMass``."""
        return np.asarray(pin.centerOfMass(self.model, self.model.createData(),
                                           np.asarray(q, dtype=float)))

    def momentum(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """``[m rdot; k_G]`` by ``pinocchio.computeCentroidalMomentum`` (world axes)."""
        data = self.model.createData()
        hg = pin.computeCentroidalMomentum(self.model, data, np.asarray(q, float),
                                           np.asarray(v, float))
        return np.concatenate([np.asarray(hg.linear), np.asarray(hg.angular)])

    def placements(self, q: ArrayLike) -> dict[str, pin.SE3]:
        """World placements of :attr:`frames` (``pinocchio.framesForwardKinematics``)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        return {f: data.oMf[self.model.getFrameId(f)].copy() for f in self.frames}

    def points(self, q: ArrayLike, frame: str, local: ArrayLike) -> NDArray[np.float64]:
        """World positions of points (rows) given in ``frame``."""
        M = self.placements(q)[frame]
        P = np.atleast_2d(np.asarray(local, dtype=float))
        return P @ np.asarray(M.rotation).T + np.asarray(M.translation)


def hand_reach(robot: WholeBody, spec: WallsRobot) -> float:
    """The mean lateral reach ``|y|`` (m) of the hands' contact points (``spec.hands``) in the
    reach posture: nominal base, ``spec.joints`` then ``spec.reach_joints``."""
    q = nominal_configuration(robot.model, spec.srdf, spec.reference,
                              {**spec.joints, **spec.reach_joints})
    ys = [abs(robot.points(q, spec.contacts[h].frame, spec.contacts[h].points)[:, 1]).mean()
          for h in spec.hands]
    return float(np.mean(ys))
