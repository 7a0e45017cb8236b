"""Symbolic (casadi) kinematics and centroidal momentum of pinocchio models.

The pip ``pin`` wheel has no ``pinocchio.casadi``, so the forward kinematics is rebuilt here by
walking pinocchio's kinematic tree with casadi ``SX`` expressions,

    oMi = oMparent(i) * jointPlacements[i] * M_joint_i(q),

and the casadi functions needed by the whole-body trajectory optimization of the thesis
(section 5.5.1, "Kinematics and dynamics constraints") are built from it: the contact-point
forward kinematics ``p_i = FK_i(q)`` (Eq. 5.56), the centre of mass ``r = com(q)`` (Eq. 5.53)
and the centroidal momentum matrix ``h_G = [m rdot; k_G] = A(q) v`` (Eq. 5.54).

Conventions are pinocchio's, so that every function matches ``framesForwardKinematics``,
``centerOfMass`` and ``computeCentroidalMap`` to round-off:

* free-flyer: ``q = [x, y, z, qx, qy, qz, qw]`` (unit quaternion, scalar last) and
  ``v = [v, omega]`` is the spatial velocity of the base *in the base frame* (local);
* every other joint's velocity is expressed in the joint's child frame;
* ``A(q)`` has rows ``[linear; angular]`` of the momentum about the centre of mass, in a frame
  with world orientation, and acts on pinocchio's ``v`` (not on ``dq``; for a free-flyer
  ``nv = nq - 1``);
* the inertia attached to the universe (joint 0, the root link of a fixed-base model) is
  ignored, as in pinocchio's ``centerOfMass``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np
import pinocchio as pin
import scipy.sparse as sp

__all__ = ["SUPPORTED_JOINTS", "CasadiKinematics", "scatter_sx", "skew_sx", "sparse_dm"]

_AXES = {"X": 0, "Y": 1, "Z": 2}

#: pinocchio joint types (``JointModel.shortname()``) handled by :class:`CasadiKinematics`.
SUPPORTED_JOINTS: tuple[str, ...] = (
    "JointModelFreeFlyer",
    "JointModelSpherical",
    "JointModelTranslation",
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
)

_Placement = tuple[ca.SX, ca.SX]  # (R 3x3, p 3x1)


def sparse_dm(A: sp.spmatrix) -> ca.DM:
    """A scipy sparse matrix as a sparse casadi ``DM`` (same pattern)."""
    return ca.DM(sp.csc_matrix(A))


def scatter_sx(values: ca.SX, n: int, rows: Sequence[int], cols: Sequence[int]) -> ca.SX:
    """The ``n x n`` SX matrix with ``values[k]`` at ``(rows[k], cols[k])`` (e.g. a Gram
    factor ``N`` of Eq. 5.21 from its lower-triangle entries), structural zeros elsewhere."""
    N = ca.SX(n, n)
    for k, (i, j) in enumerate(zip(rows, cols, strict=True)):
        N[int(i), int(j)] = values[k]
    return N


def skew_sx(w: ca.SX) -> ca.SX:
    """Cross-product matrix ``[w]x`` of a casadi 3-vector, Eq. (3.13) (:func:`cwslib.geometry.skew`
    for numbers)."""
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def _quat_to_rot(x: ca.SX, y: ca.SX, z: ca.SX, w: ca.SX) -> ca.SX:
    """Rotation matrix of the quaternion ``(x, y, z, w)``, Eigen's ``toRotationMatrix`` formula.

    This is the exact formula pinocchio evaluates (no normalization), so the result matches it
    even for slightly non-unit quaternions.
    """
    tx, ty, tz = 2 * x, 2 * y, 2 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    return ca.vertcat(
        ca.horzcat(1 - (tyy + tzz), txy - twz, txz + twy),
        ca.horzcat(txy + twz, 1 - (txx + tzz), tyz - twx),
        ca.horzcat(txz - twy, tyz + twx, 1 - (txx + tyy)),
    )


def _axis_rot(axis: int, c: ca.SX, s: ca.SX) -> ca.SX:
    """Rotation about a coordinate axis given its cosine and sine."""
    if axis == 0:
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == 1:
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _unaligned_rot(a: np.ndarray, c: ca.SX, s: ca.SX) -> ca.SX:
    """Rodrigues' formula ``c I + s [a]x + (1 - c) a a^T`` for a unit axis ``a``."""
    a_dm = ca.DM(a.reshape(3, 1))
    return c * ca.DM.eye(3) + s * skew_sx(a_dm) + (1 - c) * (a_dm @ a_dm.T)


def _unit(axis: int) -> np.ndarray:
    e = np.zeros(3)
    e[axis] = 1.0
    return e


def _joint_axis(jmodel: pin.JointModel, nq_total: int) -> np.ndarray:
    """Unit axis of an unaligned revolute/prismatic joint.

    ``JointModelRevoluteUnboundedUnaligned`` has no ``axis`` attribute in the Python bindings,
    so the axis is read from the joint's motion subspace ``S`` (``calc`` at a valid ``q``).
    """
    concrete = jmodel.extract()
    if hasattr(type(concrete), "axis"):
        return np.asarray(concrete.axis, dtype=float).reshape(3)
    jdata = jmodel.createData()
    q = np.zeros(nq_total)
    q[jmodel.idx_q] = 1.0  # (cos, sin) = (1, 0) for unbounded joints
    jmodel.calc(jdata, q)
    s = np.asarray(jdata.S, dtype=float).reshape(6)
    axis = s[3:] if "Revolute" in jmodel.shortname() else s[:3]
    return axis


def _motion_subspace(linear: np.ndarray | None, angular: np.ndarray | None) -> np.ndarray:
    """Constant 6 x nv motion subspace ``S = [S_lin; S_ang]`` in the joint's child frame.

    Only one of ``linear`` / ``angular`` (3 x nv) is given; the other block is zero.
    """
    if linear is not None:
        return np.vstack([linear, np.zeros_like(linear)])
    assert angular is not None
    return np.vstack([np.zeros_like(angular), angular])


def _joint_motion(
    jmodel: pin.JointModel, qj: ca.SX, nq_total: int
) -> tuple[ca.SX, ca.SX, np.ndarray]:
    """Joint transform ``M_joint(q_j) = (R, p)`` and local motion subspace ``S`` (6 x nv_j).

    Raises
    ------
    NotImplementedError
        For joint types not in :data:`SUPPORTED_JOINTS`.
    """
    name = jmodel.shortname()
    zero = ca.SX.zeros(3, 1)
    eye = ca.SX.eye(3)
    if name == "JointModelFreeFlyer":
        rot = _quat_to_rot(qj[3], qj[4], qj[5], qj[6])
        return rot, qj[0:3], np.eye(6)
    if name == "JointModelSpherical":
        rot = _quat_to_rot(qj[0], qj[1], qj[2], qj[3])
        return rot, zero, _motion_subspace(None, np.eye(3))
    if name == "JointModelTranslation":
        return eye, qj[0:3], _motion_subspace(np.eye(3), None)
    m = re.fullmatch(r"JointModel(R|RUB|P)([XYZ])", name)
    if m is not None:
        kind, axis = m.group(1), _AXES[m.group(2)]
        e = _unit(axis).reshape(3, 1)
        if kind == "P":
            p = ca.SX.zeros(3, 1)
            p[axis] = qj[0]
            return eye, p, _motion_subspace(e, None)
        c, s = (ca.cos(qj[0]), ca.sin(qj[0])) if kind == "R" else (qj[0], qj[1])
        return _axis_rot(axis, c, s), zero, _motion_subspace(None, e)
    if name in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned"):
        a = _joint_axis(jmodel, nq_total)
        if name == "JointModelRevoluteUnaligned":
            c, s = ca.cos(qj[0]), ca.sin(qj[0])
        else:
            c, s = qj[0], qj[1]
        return _unaligned_rot(a, c, s), zero, _motion_subspace(None, a.reshape(3, 1))
    if name == "JointModelPrismaticUnaligned":
        a = _joint_axis(jmodel, nq_total).reshape(3, 1)
        return eye, ca.DM(a) * qj[0], _motion_subspace(a, None)
    raise NotImplementedError(
        f"joint type {name!r} is not supported by CasadiKinematics "
        f"(supported: {', '.join(SUPPORTED_JOINTS)})"
    )


def _compose(a: _Placement, b: _Placement) -> _Placement:
    """SE(3) product ``a * b`` of placements ``(R, p)``."""
    return a[0] @ b[0], a[0] @ b[1] + a[1]


def _const_placement(m: pin.SE3) -> tuple[ca.DM, ca.DM]:
    return ca.DM(np.asarray(m.rotation)), ca.DM(np.asarray(m.translation).reshape(3, 1))


def _function_name(prefix: str, label: str) -> str:
    """casadi Function names must be identifiers."""
    return prefix + "_" + re.sub(r"\W", "_", label)


class CasadiKinematics:
    """casadi functions of ``q`` for frame placements, CoM and centroidal momentum matrix.

    The kinematic tree of a pinocchio model is walked once with a symbolic ``q``
    (``casadi.SX``, size ``model.nq``); each ``oMi = oMparent * jointPlacements[i] *
    M_joint(q)`` is an SX expression, and the functions below are cached ``casadi.Function``
    objects built from those expressions. They can be called numerically (returning ``DM``) or
    symbolically with ``SX``/``MX`` arguments inside an optimization problem.

    Parameters
    ----------
    model
        Pinocchio model whose joints are all in :data:`SUPPORTED_JOINTS` (e.g. from
        :func:`cwslib.robots.load_robot`).

    Raises
    ------
    NotImplementedError
        If the model contains another joint type (composite, mimic, planar, helical, ...).

    Notes
    -----
    The configuration of a free-flyer contains a unit quaternion, so ``q`` is not a vector
    space coordinate and ``v`` is not ``dq``: differentiate w.r.t. ``q`` with care. The
    centroidal momentum matrix is assembled directly on ``v`` (composite rigid-body inertias
    times world-frame joint motion subspaces), which is what Eq. 5.54 of the thesis needs.
    """

    def __init__(self, model: pin.Model) -> None:
        self.model = model
        self.nq: int = int(model.nq)
        self.nv: int = int(model.nv)
        self._q = ca.SX.sym("q", self.nq)
        self._cache: dict[object, ca.Function] = {}

        njoints = int(model.njoints)
        rot: list[ca.SX] = [ca.SX.eye(3)] * njoints
        pos: list[ca.SX] = [ca.SX.zeros(3, 1)] * njoints
        self._S_local: list[np.ndarray | None] = [None] * njoints
        for i in range(1, njoints):
            jm = model.joints[i]
            qj = self._q[jm.idx_q : jm.idx_q + jm.nq]
            r_j, p_j, s_j = _joint_motion(jm, qj, self.nq)
            lim = _compose(_const_placement(model.jointPlacements[i]), (r_j, p_j))
            parent = int(model.parents[i])
            if parent == 0:
                rot[i], pos[i] = lim
            else:
                rot[i], pos[i] = _compose((rot[parent], pos[parent]), lim)
            self._S_local[i] = s_j
        self._rot = rot
        self._pos = pos

        # Body centres of mass (world) and total mass; the universe inertia is ignored, as in
        # pinocchio's centerOfMass / computeCentroidalMap.
        self.mass: float = float(sum(model.inertias[i].mass for i in range(1, njoints)))
        self._com_w: list[ca.SX | None] = [None] * njoints
        mc_total = ca.SX.zeros(3, 1)
        for i in range(1, njoints):
            inertia = model.inertias[i]
            c_w = rot[i] @ ca.DM(np.asarray(inertia.lever).reshape(3, 1)) + pos[i]
            self._com_w[i] = c_w
            if inertia.mass != 0.0:
                mc_total = mc_total + inertia.mass * c_w
        self._com_expr = mc_total / self.mass if self.mass > 0.0 else ca.SX.zeros(3, 1)

    # ------------------------------------------------------------------ configurations
    def neutral(self) -> np.ndarray:
        """Neutral configuration (``pinocchio.neutral``): identity quaternion, zero angles."""
        return np.asarray(pin.neutral(self.model), dtype=float)

    def random_configuration(
        self,
        rng: np.random.Generator | int | None = None,
        translation_bound: float = 1.0,
    ) -> np.ndarray:
        """Random configuration within the model's joint limits.

        Bounded coordinates are drawn uniformly between ``model.lowerPositionLimit`` and
        ``model.upperPositionLimit``; unbounded ones (free-flyer translation) uniformly in
        ``[-translation_bound, translation_bound]``; quaternions uniformly on SO(3) (normalized
        Gaussian 4-vectors) and continuous joints' ``(cos, sin)`` from a uniform angle. The
        result is projected with ``pinocchio.normalize``.

        Parameters
        ----------
        rng
            numpy Generator or seed (reproducible, unlike ``pinocchio.randomConfiguration``).
        translation_bound
            Range used for unbounded coordinates.

        Returns
        -------
        numpy.ndarray
            Configuration of size ``nq``.
        """
        gen = np.random.default_rng(rng)
        model = self.model
        lo = np.array(model.lowerPositionLimit, dtype=float)
        hi = np.array(model.upperPositionLimit, dtype=float)
        bad = ~np.isfinite(lo) | ~np.isfinite(hi) | (np.abs(lo) > 1e100) | (np.abs(hi) > 1e100)
        lo[bad], hi[bad] = -translation_bound, translation_bound
        q = gen.uniform(lo, hi)
        for i in range(1, int(model.njoints)):
            jm = model.joints[i]
            name, iq = jm.shortname(), jm.idx_q
            if name in ("JointModelFreeFlyer", "JointModelSpherical"):
                k = iq + (3 if name == "JointModelFreeFlyer" else 0)
                quat = gen.standard_normal(4)
                q[k : k + 4] = quat / np.linalg.norm(quat)
            elif name.startswith("JointModelRUB") or name == "JointModelRevoluteUnboundedUnaligned":
                angle = gen.uniform(-np.pi, np.pi)
                q[iq : iq + 2] = np.cos(angle), np.sin(angle)
        return np.asarray(pin.normalize(model, q), dtype=float)

    def random_velocity(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """Standard-normal velocity vector of size ``nv``."""
        return np.random.default_rng(rng).standard_normal(self.nv)

    # ------------------------------------------------------------------ helpers
    @property
    def q(self) -> ca.SX:
        """The symbolic configuration (``SX``, ``nq x 1``) the expressions are built on."""
        return self._q

    def frame_id(self, frame: str | int) -> int:
        """Index of a frame given its name (``model.getFrameId``) or index.

        Raises
        ------
        KeyError
            If there is no such frame.
        """
        if isinstance(frame, str):
            if not self.model.existFrame(frame):
                raise KeyError(f"no frame named {frame!r} in model {self.model.name!r}")
            return int(self.model.getFrameId(frame))
        idx = int(frame)
        if not 0 <= idx < self.model.nframes:
            raise KeyError(f"frame index {idx} out of range [0, {self.model.nframes})")
        return idx

    def frame_placement_expr(self, frame: str | int) -> tuple[ca.SX, ca.SX]:
        """World placement ``(R, p)`` of a frame as SX expressions of :attr:`q`."""
        f = self.model.frames[self.frame_id(frame)]
        j = int(f.parentJoint)
        return _compose((self._rot[j], self._pos[j]), _const_placement(f.placement))

    def _cached(self, key: object, build: Callable[[], ca.Function]) -> ca.Function:
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]

    # ------------------------------------------------------------------ functions
    def frame_placement(self, frame: str | int) -> ca.Function:
        """Forward kinematics of one frame (``FK_i`` of Eq. 5.56).

        Parameters
        ----------
        frame
            Frame name or index (joint frames carry the joint's name; links, fixed joints and
            operational frames such as feet or hands are also frames).

        Returns
        -------
        casadi.Function
            ``q -> (R, p)``: rotation (3 x 3) and position (3) of the frame in the world,
            matching ``pinocchio.framesForwardKinematics`` ``data.oMf[frame]``.
        """
        fid = self.frame_id(frame)

        def build() -> ca.Function:
            r, p = self.frame_placement_expr(fid)
            name = _function_name("placement", self.model.frames[fid].name)
            return ca.Function(name, [self._q], [r, p], ["q"], ["R", "p"])

        return self._cached(("placement", fid), build)

    def frame_position(self, frame: str | int) -> ca.Function:
        """Position of a frame in the world, ``p_i = FK_i(q)`` (Eq. 5.56).

        Returns
        -------
        casadi.Function
            ``q -> p`` (3).
        """
        fid = self.frame_id(frame)

        def build() -> ca.Function:
            _, p = self.frame_placement_expr(fid)
            name = _function_name("position", self.model.frames[fid].name)
            return ca.Function(name, [self._q], [p], ["q"], ["p"])

        return self._cached(("position", fid), build)

    def frame_placements(self, frames: Sequence[str | int] | None = None) -> ca.Function:
        """Forward kinematics of several frames in one function (one graph, shared subtrees).

        Parameters
        ----------
        frames
            Frame names or indices; all frames of the model if ``None``.

        Returns
        -------
        casadi.Function
            ``q -> (R, p)`` with ``R`` of shape 3 x 3k (``R[:, 3j:3j+3]`` is frame ``j``'s
            rotation) and ``p`` of shape 3 x k.
        """
        ids = tuple(
            range(self.model.nframes) if frames is None else (self.frame_id(f) for f in frames)
        )

        def build() -> ca.Function:
            pls = [self.frame_placement_expr(i) for i in ids]
            r = ca.horzcat(*[pl[0] for pl in pls])
            p = ca.horzcat(*[pl[1] for pl in pls])
            return ca.Function("frame_placements", [self._q], [r, p], ["q"], ["R", "p"])

        return self._cached(("placements", ids), build)

    def com(self) -> ca.Function:
        """Centre of mass ``r = com(q)`` (Eq. 5.53), as ``pinocchio.centerOfMass``.

        Returns
        -------
        casadi.Function
            ``q -> r`` (3), world frame.
        """
        return self._cached(
            "com", lambda: ca.Function("com", [self._q], [self._com_expr], ["q"], ["com"])
        )

    def centroidal_momentum_matrix_expr(self) -> ca.SX:
        """``A(q)`` (6 x nv) as an SX expression of :attr:`q`; see
        :meth:`centroidal_momentum_matrix`."""
        model = self.model
        njoints = int(model.njoints)
        # Composite rigid-body inertias of each subtree about the world origin, world axes:
        # mass M, first moment mc = sum m_i c_i, and Ibar = sum (I_i^w - m_i [c_i]x^2).
        big_m = [0.0] * njoints
        mc: list[ca.SX] = [ca.SX.zeros(3, 1) for _ in range(njoints)]
        ibar: list[ca.SX] = [ca.SX.zeros(3, 3) for _ in range(njoints)]
        for i in range(njoints - 1, 0, -1):
            inertia = model.inertias[i]
            m_i = float(inertia.mass)
            if m_i != 0.0 or np.any(np.asarray(inertia.inertia) != 0.0):
                c_w = self._com_w[i]
                i_w = self._rot[i] @ ca.DM(np.asarray(inertia.inertia)) @ self._rot[i].T
                sc = skew_sx(c_w)
                big_m[i] += m_i
                mc[i] = mc[i] + m_i * c_w
                ibar[i] = ibar[i] - m_i * (sc @ sc) + i_w
            parent = int(model.parents[i])
            if parent > 0:
                big_m[parent] += big_m[i]
                mc[parent] = mc[parent] + mc[i]
                ibar[parent] = ibar[parent] + ibar[i]

        com = self._com_expr
        cols: list[ca.SX] = []
        for j in range(1, njoints):
            s_loc = self._S_local[j]
            assert s_loc is not None
            r, p = self._rot[j], self._pos[j]
            # World-frame motion subspace Ad(oMj) S: [R S_lin + p x (R S_ang); R S_ang].
            s_lin = r @ ca.DM(s_loc[:3])
            s_ang = r @ ca.DM(s_loc[3:])
            s_lin = s_lin + skew_sx(p) @ s_ang
            skew_mc = skew_sx(mc[j])
            lin = big_m[j] * s_lin - skew_mc @ s_ang
            ang_o = skew_mc @ s_lin + ibar[j] @ s_ang
            cols.append(ca.vertcat(lin, ang_o - skew_sx(com) @ lin))
        if not cols:
            return ca.SX.zeros(6, 0)
        return ca.horzcat(*cols)

    def centroidal_momentum_matrix(self) -> ca.Function:
        """Centroidal momentum matrix ``A(q)`` of Eq. 5.54, ``h_G = [m rdot; k_G] = A(q) v``.

        Matches ``pinocchio.computeCentroidalMap``: rows ``[linear; angular]`` of the momentum,
        the angular part about the centre of mass, both in world-aligned axes; columns act on
        pinocchio's velocity ``v`` (free-flyer velocity in the base frame). Assembled as
        ``A[:, j] = X_G^* Ic_j Ad(oMj) S_j`` with ``Ic_j`` the composite inertia of the subtree
        of joint ``j`` (the centroidal composite rigid-body algorithm of Orin et al.).

        Returns
        -------
        casadi.Function
            ``q -> A`` (6 x nv).
        """
        return self._cached(
            "ag",
            lambda: ca.Function(
                "centroidal_momentum_matrix",
                [self._q],
                [self.centroidal_momentum_matrix_expr()],
                ["q"],
                ["A"],
            ),
        )

    def centroidal_momentum(self) -> ca.Function:
        """Centroidal momentum ``h_G = A(q) v`` (Eq. 5.54) as a function of ``(q, v)``.

        Returns
        -------
        casadi.Function
            ``(q, v) -> h`` (6): ``[m rdot; k_G]``.
        """

        def build() -> ca.Function:
            v = ca.SX.sym("v", self.nv)
            a = self.centroidal_momentum_matrix()(self._q)
            return ca.Function("centroidal_momentum", [self._q, v], [a @ v], ["q", "v"], ["h"])

        return self._cached("h", build)
