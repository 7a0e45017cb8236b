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
from cwslib.walls.integration import configuration_integrator

__all__ = ["WholeBody", "match_joints", "nominal_configuration"]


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
