"""The chapter-6 pusher-block system: two point-mass pushers, a block with Coulomb friction on
the table, first-order contact-force sensors (thesis Eq. 6.1-6.9, guards Eq. 6.13-6.14).

State ``x = [p0, p1, p2, zeta1, zeta2, pd0, pd1, pd2]`` (:data:`STATE`), output
``y = [p1, p2, zeta1, zeta2, pd1, pd2]`` (:data:`OUTPUT`, ``y = C x``). The controller is the
linear output feedback ``u = K y + b`` of Algorithm 3; the initial one is an LQR per pusher
plus the force feedback ``+-gamma zeta`` (Eq. 6.35-6.36).

Sign conventions (derived from the dynamics, the thesis disagrees with itself twice):

* Eq. (6.8): ``zeta_i' = k (lambda_i - zeta_i)``; Eq. (6.21) writes ``k (zeta_i - lambda_i)``,
  a typo: with it the superposition argument of Sec. 6.2.2 would not hold.
* Eq. (6.3): the block feels ``+lambda_1 - lambda_2``, so the impulse of pusher 2 changes the
  block velocity by ``-Lambda_2 / m`` (Eq. 6.20); Eq. (6.30) writes ``+1/m``, a typo. This
  module (and the SOS program) uses ``-1/m``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from cwslib.settings import positive, require

__all__ = ["STATE", "OUTPUT", "PusherBlock", "Controller", "lqr_controller", "output_matrix",
           "impulse_direction", "flow", "guards", "guard_rates", "impact_map",
           "contact_forces", "target_state"]

STATE = ("p0", "p1", "p2", "zeta1", "zeta2", "pd0", "pd1", "pd2")
OUTPUT = ("p1", "p2", "zeta1", "zeta2", "pd1", "pd2")
P0, P1, P2, Z1, Z2, V0, V1, V2 = range(8)


@dataclass(frozen=True)
class PusherBlock:
    """Model parameters (SI units, Eq. 6.1-6.9, all > 0). The thesis gives only ``k = 50``
    (a 20 ms sensor); the rest are assumptions (``conf/lyapunov/config.yaml``)."""

    m: float = 1.0       # block mass
    m1: float = 0.5      # pusher masses
    m2: float = 0.5
    l: float = 0.05      # block half-width  # noqa: E741 - the thesis's name
    mu: float = 0.4      # table friction
    g: float = 9.81
    k: float = 50.0      # sensor gain (thesis)

    def __post_init__(self) -> None:
        require(positive(self, "m", "m1", "m2", "l", "mu", "g", "k"))

    @property
    def friction_acc(self) -> float:
        """``mu g``: the block's deceleration when sliding."""
        return self.mu * self.g


@dataclass(frozen=True)
class Controller:
    """``u = K y + b`` (Algorithm 3), ``K`` (2, 6), ``b`` (2,)."""

    K: NDArray[np.float64]
    b: NDArray[np.float64]

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Thrusts ``u`` (..., 2) at states ``x`` (..., 8): the block is never read."""
        X = np.asarray(x, dtype=float)
        return X @ (self.K @ output_matrix()).T + self.b


def output_matrix() -> NDArray[np.float64]:
    """``C`` with ``y = C x`` (6, 8)."""
    C = np.zeros((6, 8))
    C[np.arange(6), [P1, P2, Z1, Z2, V1, V2]] = 1.0
    return C


def target_state(params: PusherBlock) -> NDArray[np.float64]:
    """The grasp the LQR aims at: block at 0, pushers at ``-+l`` at rest, no force."""
    x = np.zeros(8)
    x[P1], x[P2] = -params.l, params.l
    return x


def lqr_controller(params: PusherBlock, q_pos: float, q_vel: float, r: float,
                   gamma: float) -> tuple[Controller, NDArray[np.float64]]:
    """The initial policy of Eq. (6.35)-(6.36) and its LQR cost-to-go.

    Each pusher ``m_i pdd_i = u_i`` gets the LQR gain of ``Q = diag(q_pos, q_vel)``,
    ``R = r``, towards ``p_1 = -l``, ``p_2 = l``, plus ``+gamma zeta_1`` / ``-gamma zeta_2``.

    Returns
    -------
    controller : Controller
    P : ndarray (2, 2, 2)
        The cost-to-go ``e_i^T P_i e_i`` of pusher ``i`` with ``e_i = [p_i -+ l, pd_i]``.
    """
    K = np.zeros((2, 6))
    b = np.zeros(2)
    Ps = []
    for i, (mass, target, sign) in enumerate(((params.m1, -params.l, 1.0),
                                              (params.m2, params.l, -1.0))):
        A = np.array([[0.0, 1.0], [0.0, 0.0]])
        B = np.array([[0.0], [1.0 / mass]])
        Q = np.diag([q_pos, q_vel])
        P = sla.solve_continuous_are(A, B, Q, np.array([[r]]))
        Ki = -(B.T @ P) / r                      # u = Ki [p - target, pd]
        K[i, i] = Ki[0, 0]                       # y index i: p_i
        K[i, 4 + i] = Ki[0, 1]                   # y index 4 + i: pd_i
        K[i, 2 + i] = sign * gamma               # +gamma zeta1, -gamma zeta2
        b[i] = -Ki[0, 0] * target
        Ps.append(P)
    return Controller(K, b), np.array(Ps)


def guards(x: ArrayLike, params: PusherBlock) -> NDArray[np.float64]:
    """``phi_1 = p0 - p1 - l``, ``phi_2 = p2 - p0 - l`` (Eq. 6.13-6.14), shape (..., 2)."""
    X = np.asarray(x, dtype=float)
    return np.stack([X[..., P0] - X[..., P1] - params.l, X[..., P2] - X[..., P0] - params.l], -1)


def guard_rates(x: ArrayLike) -> NDArray[np.float64]:
    """``phi_1' = pd0 - pd1``, ``phi_2' = pd2 - pd0``, shape (..., 2)."""
    X = np.asarray(x, dtype=float)
    return np.stack([X[..., V0] - X[..., V1], X[..., V2] - X[..., V0]], -1)


def impulse_direction(i: int, params: PusherBlock) -> NDArray[np.float64]:
    """The state change per unit impulse of pusher ``i`` (Eq. 6.19-6.20; Eq. 6.29-6.30 with
    the block row of Eq. 6.30 taken from Eq. 6.20)."""
    d = np.zeros(8)
    if i == 1:
        d[Z1], d[V0], d[V1] = params.k, 1.0 / params.m, -1.0 / params.m1
    elif i == 2:
        d[Z2], d[V0], d[V2] = params.k, -1.0 / params.m, 1.0 / params.m2
    else:
        raise ValueError("pusher index is 1 or 2")
    return d


def flow(x: ArrayLike, u: ArrayLike, lam: ArrayLike, params: PusherBlock) -> NDArray[np.float64]:
    """``x'`` for thrusts ``u`` (..., 2) and forces ``lam = [lambda0, lambda1, lambda2]``
    (Eq. 6.1-6.3, 6.8-6.9), vectorized over leading axes."""
    X = np.asarray(x, dtype=float)
    U = np.asarray(u, dtype=float)
    L = np.asarray(lam, dtype=float)
    d = np.empty(np.broadcast_shapes(X.shape, L.shape[:-1] + (8,), U.shape[:-1] + (8,)))
    d[..., P0], d[..., P1], d[..., P2] = X[..., V0], X[..., V1], X[..., V2]
    d[..., Z1] = params.k * (L[..., 1] - X[..., Z1])
    d[..., Z2] = params.k * (L[..., 2] - X[..., Z2])
    d[..., V0] = (L[..., 0] + L[..., 1] - L[..., 2]) / params.m
    d[..., V1] = (U[..., 0] - L[..., 1]) / params.m1
    d[..., V2] = (U[..., 1] + L[..., 2]) / params.m2
    return d


def contact_forces(x: ArrayLike, u: ArrayLike, active: tuple[bool, bool], friction: int,
                   params: PusherBlock) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Forces ``[lambda0, lambda1, lambda2]`` and accelerations ``[a0, a1, a2]`` of one
    contact mode: pusher ``i`` in sustained contact when ``active[i-1]`` (its relative
    acceleration is zero), the block sliding (``friction = +-1``: ``lambda0 = -+mu m g``) or
    sticking (``friction = 0``: ``a0 = 0``). A 6 x 6 linear solve."""
    u = np.asarray(u, dtype=float)
    m, m1, m2 = params.m, params.m1, params.m2
    # unknowns a0 a1 a2 l0 l1 l2
    A = np.zeros((6, 6))
    rhs = np.zeros(6)
    A[0, [0, 3, 4, 5]] = [m, -1.0, -1.0, 1.0]
    A[1, [1, 4]] = [m1, 1.0]
    rhs[1] = u[0]
    A[2, [2, 5]] = [m2, -1.0]
    rhs[2] = u[1]
    if active[0]:
        A[3, [0, 1]] = [1.0, -1.0]
    else:
        A[3, 4] = 1.0
    if active[1]:
        A[4, [0, 2]] = [1.0, -1.0]
    else:
        A[4, 5] = 1.0
    if friction == 0:
        A[5, 0] = 1.0
    else:
        A[5, 3] = 1.0
        rhs[5] = -friction * params.mu * m * params.g
    sol = np.linalg.solve(A, rhs)
    return sol[3:], sol[:3]


def impact_map(x: ArrayLike, params: PusherBlock, tol: float = 1e-12) -> NDArray[np.float64]:
    """The state after inelastic impacts at ``x`` (both guards may be closed): impulses
    ``Lambda >= 0`` with zero post-impact approach velocity on every closed guard that was
    approaching, complementary (an impulse LCP over the closed guards). Table friction is a
    bounded force, so it gives no impulse: the momentum of the three bodies is conserved."""
    x = np.asarray(x, dtype=float).copy()
    phi = guards(x, params)
    closed = [i for i in (1, 2) if phi[i - 1] <= 1e-9]
    D = np.stack([impulse_direction(i, params) for i in (1, 2)])   # (2, 8)
    # relative velocity change per unit impulse: W[i, j] = d phi_i' / d Lambda_j
    G = np.array([[1.0, -1.0, 0.0], [-1.0, 0.0, 1.0]])             # phi' = G [pd0 pd1 pd2]
    W = G @ D[:, V0:].T
    rate = guard_rates(x)
    for subset in ((1, 2), (1,), (2,)):
        if not set(subset) <= set(closed):
            continue
        idx = [i - 1 for i in subset]
        lam = np.zeros(2)
        lam[idx] = np.linalg.solve(W[np.ix_(idx, idx)], -rate[idx])
        post = rate + W @ lam
        if np.all(lam >= -tol) and all(post[i - 1] >= -1e-9 for i in closed):
            return x + np.maximum(lam, 0.0) @ D
    return x
