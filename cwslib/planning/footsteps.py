"""Footsteps (given, as the thesis takes them from a footstep planner) and the DRC terrain.

The tilted-cinderblock course follows Drake's ``runAtlasWalkingTiltedBlocks``: blocks of
0.39 x 0.39 x 0.146 m in two columns and seven rows, each pitched -15 degrees with a yaw that
cycles through 0, pi/2, pi, -pi/2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contact_sets import rectangle_contacts, rpy_to_rotation
from cwslib.contacts import Contact
from cwslib.geometry import tangent_basis

__all__ = [
    "Footstep",
    "Block",
    "surface_rotation",
    "rectangle_corners",
    "flat_footsteps",
    "cinderblock_course",
    "cinderblock_footsteps",
]

#: Unit rectangle corners ``(+x +y), (-x +y), (-x -y), (+x -y)`` (polygon order).
_RECTANGLE = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [-1.0, -1.0, 0.0], [1.0, -1.0, 0.0]])


def surface_rotation(normal: ArrayLike, forward: ArrayLike = (1.0, 0.0, 0.0)) -> NDArray:
    """Sole frame with z = ``normal`` and x = ``forward`` projected onto the surface: the
    columns ``(t1, t2, n)`` of :func:`cwslib.geometry.tangent_basis` with ``forward`` as the
    tangent (so y = z x x)."""
    return np.stack(tangent_basis(normal, forward), axis=1)




def rectangle_corners(center: ArrayLike, rotation: ArrayLike, half_length: ArrayLike,
                      half_width: ArrayLike) -> NDArray[np.float64]:
    """Corners of the rectangle ``center +- half_length x +- half_width y`` with ``x, y`` the
    first two columns of ``rotation``, in polygon order ``(+, +), (-, +), (-, -), (+, -)``.

    Broadcasts over leading dimensions: ``center`` (..., 3), ``rotation`` (..., 3, 3), the
    half sizes (...); returns (..., 4, 3).
    """
    c = np.asarray(center, dtype=float)
    R = np.asarray(rotation, dtype=float)
    hl, hw = np.broadcast_arrays(np.asarray(half_length, float), np.asarray(half_width, float))
    half = np.stack([hl, hw, np.zeros_like(hl)], axis=-1)  # (..., 3)
    local = _RECTANGLE * half[..., None, :]  # (..., 4, 3)
    return c[..., None, :] + local @ np.swapaxes(R, -1, -2)


@dataclass(frozen=True, eq=False)
class Footstep:
    """A sole placed on a support surface.

    Attributes
    ----------
    side : str
        ``"left"`` or ``"right"``.
    position : ndarray, shape (3,)
        Sole centre in the world frame.
    rotation : ndarray, shape (3, 3)
        Sole frame; its z axis is the support surface normal, its x axis the foot's forward.
    half_length, half_width : float
        Half sizes of the sole rectangle.
    mu : float
        Friction coefficient of the surface.
    num_edges : int
        Edges of each corner's linearized friction cone.
    """

    side: str
    position: NDArray[np.float64]
    rotation: NDArray[np.float64]
    half_length: float
    half_width: float
    mu: float
    num_edges: int = 4

    @property
    def normal(self) -> NDArray[np.float64]:
        """Support surface normal."""
        return self.rotation[:, 2]

    @cached_property
    def _contacts(self) -> tuple[Contact, ...]:
        return tuple(rectangle_contacts(self.position, self.rotation, self.half_length,
                                        self.half_width, self.mu, self.num_edges))

    def contacts(self) -> list[Contact]:
        """The four sole corners as contacts (Eq. 3.2 cones, edge 0 along the foot's x)."""
        return list(self._contacts)

    def corners(self) -> NDArray[np.float64]:
        """Corner positions (the contacts' points, in their order), shape (4, 3)."""
        return np.array([c.position for c in self.contacts()])


def flat_footsteps(
    num_steps: int,
    step_length: float,
    step_width: float,
    half_length: float,
    half_width: float,
    mu: float,
    num_edges: int = 4,
    first: str = "right",
) -> list[Footstep]:
    """Straight walk on flat ground: the two initial feet, then ``num_steps`` steps.

    The first two entries are the initial left and right feet at x = 0; steps alternate
    starting with ``first``, each advancing ``step_length`` (the last step closes the feet).
    """
    R = np.eye(3)
    feet = {"left": 0.0, "right": 0.0}
    y = {"left": step_width / 2, "right": -step_width / 2}
    out = [Footstep(s, np.array([0.0, y[s], 0.0]), R, half_length, half_width, mu, num_edges)
           for s in ("left", "right")]
    side = first
    for k in range(num_steps):
        other = "left" if side == "right" else "right"
        target = feet[other] + step_length if k < num_steps - 1 else feet[other]
        feet[side] = target
        out.append(Footstep(side, np.array([target, y[side], 0.0]), R, half_length,
                            half_width, mu, num_edges))
        side = other
    return out


@dataclass(frozen=True)
class Block:
    """A tilted cinderblock: centre of its top face, orientation (rpy) and size."""

    top_center: tuple[float, float, float]
    rpy: tuple[float, float, float]
    size: tuple[float, float, float] = (0.39, 0.39, 0.146)

    @property
    def rotation(self) -> NDArray[np.float64]:
        """``Rz(yaw) Ry(pitch) Rx(roll)``."""
        return rpy_to_rotation(*self.rpy)

    @property
    def normal(self) -> NDArray[np.float64]:
        """Normal of the top face."""
        return self.rotation[:, 2]

    def top_corners(self) -> NDArray[np.float64]:
        """Corners of the top face in polygon order, shape (4, 3)."""
        return rectangle_corners(self.top_center, self.rotation, self.size[0] / 2,
                                 self.size[1] / 2)

    def faces(self) -> NDArray[np.float64]:
        """The six faces ``-x, +x, -y, +y, -z, +z`` (the last is the top face), each a
        quadrilateral in polygon order, shape (6, 4, 3)."""
        top = self.top_corners()
        bottom = top - self.size[2] * self.normal
        side = [[1, 2], [0, 3], [3, 2], [0, 1]]  # top corners on the -x, +x, -y, +y sides
        quads = [np.vstack([top[i], bottom[i[::-1]]]) for i in map(np.array, side)]
        return np.stack([*quads, bottom, top])


def cinderblock_course(
    columns_y: Sequence[float] = (0.0, -0.4),
    rows_x: Sequence[float] = tuple(0.4 + 0.4 * k for k in range(7)),
    heights: Sequence[Sequence[float]] = ((0.2, 0.2, 0.2, 0.2, 0.35, 0.35, 0.2),
                                          (0.2, 0.2, 0.2, 0.35, 0.5, 0.35, 0.2)),
    pitch_deg: float = -15.0,
    yaw_start: Sequence[float] = (0.0, -np.pi / 2),
) -> list[list[Block]]:
    """The DRC tilted-cinderblock course, ``blocks[column][row]``.

    Yaw cycles 0, pi/2, pi, -pi/2 along each column, starting at ``yaw_start[column]``.
    """
    cycle = [0.0, np.pi / 2, np.pi, -np.pi / 2]
    out = []
    for c, y in enumerate(columns_y):
        start = int(np.argmin([abs(np.angle(np.exp(1j * (a - yaw_start[c])))) for a in cycle]))
        col = []
        for r, x in enumerate(rows_x):
            yaw = cycle[(start + r) % 4]
            col.append(Block((float(x), float(y), float(heights[c][r])),
                             (0.0, np.deg2rad(pitch_deg), yaw)))
        out.append(col)
    return out


def cinderblock_footsteps(
    blocks: list[list[Block]],
    half_length: float,
    half_width: float,
    mu_blocks: float,
    mu_ground: float,
    num_edges: int = 4,
    offsets: Sequence[Sequence[float]] | None = None,
    start_x: float = 0.0,
    end_x: float | None = None,
) -> list[Footstep]:
    """Footsteps across the course: both feet on flat ground at ``start_x`` (left on column 0,
    right on column 1), then right and left on each row in turn, then both feet on flat
    ground at ``end_x``. ``offsets[k]`` shifts step k's sole centre (x, y) on its block top
    (within +-0.03 x +-0.11 m of the centre in the thesis setup)."""
    left_col, right_col = blocks
    ys = (left_col[0].top_center[1], right_col[0].top_center[1])
    flat = np.eye(3)
    out = [Footstep("left", np.array([start_x, ys[0], 0.0]), flat, half_length, half_width,
                    mu_ground, num_edges),
           Footstep("right", np.array([start_x, ys[1], 0.0]), flat, half_length, half_width,
                    mu_ground, num_edges)]
    k = 0
    for row in range(len(left_col)):
        for side, block in (("right", right_col[row]), ("left", left_col[row])):
            dx, dy = (0.0, 0.0) if offsets is None else offsets[k]
            R = surface_rotation(block.normal)
            # shift within the tilted top face along the sole's forward / lateral directions
            p = np.asarray(block.top_center) + dx * R[:, 0] + dy * R[:, 1]
            out.append(Footstep(side, p, R, half_length, half_width, mu_blocks, num_edges))
            k += 1
    last_x = left_col[-1].top_center[0] + 0.4 if end_x is None else end_x
    out.append(Footstep("right", np.array([last_x, ys[1], 0.0]), flat, half_length,
                        half_width, mu_ground, num_edges))
    out.append(Footstep("left", np.array([last_x, ys[0], 0.0]), flat, half_length,
                        half_width, mu_ground, num_edges))
    return out
