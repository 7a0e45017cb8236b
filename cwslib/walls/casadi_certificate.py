"""The certificate of Eq. (5.19) as smooth casadi equalities, Gram matrices ``M = N N^T``.

One :class:`CasadiCertificate` per contact mode (number of unbounded rays, edges of each
bounded contact): its :meth:`CasadiCertificate.function` is a small named casadi Function

    (w, rays, hand_rays, z, fixed) -> coefficient residual of Eq. (5.19a)

with ``w`` the normalized contact wrench (6), ``rays`` (6 x R) and ``hand_rays`` (6 x E) the
normalized wrench rays (bounded ones scaled by ``max_force / m g``), ``z`` the certificate's
decision vector and ``fixed`` the vectorized multiplier Grams when they are held fixed. The
Minkowski-sum vertices (Eq. 5.12) are formed inside from ``hand_rays``. ``z`` stacks ``eps``,
the coefficients of ``l1`` and the lower triangles of the factors ``N`` (Eq. 5.21; row by row,
``numpy.tril_indices`` order) of the free Gram matrices, in the order ``l2_<r>``, ``l3``,
``l4_<j>``, ``main``.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from cwslib.posture import gram_factor
from cwslib.robots.casadi_model import scatter_sx, sparse_dm
from cwslib.walls.certificate import CertificateLayout, GramCertificate, minkowski_vertex_index

__all__ = ["CasadiCertificate"]


class CasadiCertificate:
    """Eq. (5.19a) for one contact mode as casadi equalities.

    Parameters
    ----------
    num_rays : int
        Rays of the unbounded contacts.
    hand_edges : sequence of int
        Edges of each bounded contact (its polytope has one vertex per edge plus 0).
    S : ndarray, shape (6, 6)
        Normalized disturbance metric (:meth:`NormalizedFrame.metric`), fixed.
    fixed_multipliers : bool
        Hold ``l2, l3, l4`` fixed (their Gram matrices enter through ``fixed``); then only
        ``eps``, ``l1`` and the main factor are decisions.
    """

    def __init__(
        self,
        num_rays: int,
        hand_edges: Sequence[int],
        S: NDArray[np.float64],
        fixed_multipliers: bool = False,
    ) -> None:
        self.num_rays = int(num_rays)
        self.hand_edges = tuple(int(e) for e in hand_edges)
        self.layout = lay = CertificateLayout(bool(self.hand_edges))
        self.fixed_multipliers = bool(fixed_multipliers)
        combos = minkowski_vertex_index(self.hand_edges) if self.hand_edges else []
        self.num_vertices = len(combos)
        offsets = np.concatenate([[0], np.cumsum(self.hand_edges)]).astype(int)
        C = np.zeros((len(combos), int(offsets[-1])))
        for j, combo in enumerate(combos):
            for h, k in enumerate(combo):
                if k:
                    C[j, offsets[h] + k - 1] = 1.0
        self._combine = C  # vertices (as columns) = hand_rays @ C^T
        mult = [f"l2_{r}" for r in range(self.num_rays)]
        if lay.bounded:
            mult += ["l3"] + [f"l4_{j}" for j in range(self.num_vertices)]
        self.multiplier_names = mult
        self.sizes = {n: len(lay.ray_basis) for n in mult if n.startswith("l2")}
        self.sizes.update({n: len(lay.bnd_basis) for n in mult if not n.startswith("l2")})
        self.sizes["main"] = len(lay.main_basis)
        self.free_names = (["main"] if fixed_multipliers else [*mult, "main"])
        self.fixed_names = mult if fixed_multipliers else []
        self.num_l1 = len(lay.l1_monomials)
        k = 1 + self.num_l1
        self.slices: dict[str, slice] = {}
        for n in self.free_names:
            m = self.sizes[n]
            self.slices[n] = slice(k, k + m * (m + 1) // 2)
            k += m * (m + 1) // 2
        self.size = k
        self.fixed_size = int(sum(self.sizes[n] ** 2 for n in self.fixed_names))
        self._S = np.asarray(S, dtype=float)
        self._function: ca.Function | None = None

    # ------------------------------------------------------------------ layout of z
    def diagonal_indices(self, name: str) -> NDArray[np.int64]:
        """Positions in ``z`` of the diagonal of the factor of Gram ``name``."""
        rows, cols = np.tril_indices(self.sizes[name])
        return self.slices[name].start + np.flatnonzero(rows == cols)

    def _factor(self, z: ca.SX, name: str) -> ca.SX:
        n = self.sizes[name]
        rows, cols = np.tril_indices(n)
        return scatter_sx(z[self.slices[name]], n, rows, cols)

    def _gram_vecs(self, z: ca.SX, fixed: ca.SX, names: Sequence[str]) -> ca.SX:
        """Columns ``vec(M)`` of the Gram matrices ``names`` (free: ``N N^T``; fixed: input)."""
        cols = []
        offset = 0
        fixed_pos = {}
        for n in self.fixed_names:
            fixed_pos[n] = offset
            offset += self.sizes[n] ** 2
        for n in names:
            if n in self.slices:
                N = self._factor(z, n)
                cols.append(ca.vec(ca.mtimes(N, N.T)))
            else:
                s = self.sizes[n] ** 2
                cols.append(fixed[fixed_pos[n] : fixed_pos[n] + s])
        return ca.horzcat(*cols) if cols else ca.SX(0, 0)

    # ------------------------------------------------------------------ residual
    def residual(self, w: ca.SX, rays: ca.SX, hand_rays: ca.SX, z: ca.SX, fixed: ca.SX) -> ca.SX:
        """Coefficient residual of Eq. (5.19a), one entry per layout monomial."""
        lay = self.layout
        nm = lay.num_monomials
        t = ca.SX.zeros(nm)
        for k in range(6):
            t[lay.i_a[k]] = w[k]
        if lay.bounded:
            t[lay.i_b] = 1.0
        t[lay.i_const] = t[lay.i_const] - z[0]
        res = t - ca.mtimes(sparse_dm(lay.l1_map(self._S)), z[1 : 1 + self.num_l1])
        if self.num_rays:
            Y = self._gram_vecs(z, fixed, [f"l2_{r}" for r in range(self.num_rays)])
            for k in range(6):
                res = res - ca.mtimes(sparse_dm(lay.XG_ray[k]), ca.mtimes(Y, rays[k, :].T))
        if lay.bounded:
            res = res - ca.mtimes(sparse_dm(lay.XG_bnd[6]), self._gram_vecs(z, fixed, ["l3"]))
            verts = ca.mtimes(hand_rays, ca.DM(self._combine.T))  # 6 x V
            Y4 = self._gram_vecs(z, fixed, [f"l4_{j}" for j in range(self.num_vertices)])
            for k in range(6):
                res = res - ca.mtimes(sparse_dm(lay.XG_bnd[k]), ca.mtimes(Y4, verts[k, :].T))
            res = res - ca.mtimes(sparse_dm(lay.XG_bnd[6]), ca.sum2(Y4))
        return res - ca.mtimes(sparse_dm(lay.G_main), self._gram_vecs(z, fixed, ["main"]))

    @property
    def name(self) -> str:
        """Function name, e.g. ``cert_R8_H3x3_free``."""
        hands = "x".join(str(e) for e in self.hand_edges) or "0"
        kind = "fixed" if self.fixed_multipliers else "free"
        return f"cert_R{self.num_rays}_H{hands}_{kind}"

    def function(self) -> ca.Function:
        """``(w, rays, hand_rays, z, fixed) -> residual`` (built once)."""
        if self._function is None:
            w = ca.SX.sym("w", 6)
            rays = ca.SX.sym("rays", 6, self.num_rays)
            hr = ca.SX.sym("hand_rays", 6, int(sum(self.hand_edges)))
            z = ca.SX.sym("z", self.size)
            fixed = ca.SX.sym("fixed", self.fixed_size)
            self._function = ca.Function(
                self.name,
                [w, rays, hr, z, fixed],
                [self.residual(w, rays, hr, z, fixed)],
                ["w", "rays", "hand_rays", "z", "fixed"],
                ["residual"],
            )
        return self._function

    # ------------------------------------------------------------------ packing
    def pack(self, cert: GramCertificate) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(z, fixed)`` from an SDP certificate (factors of its Gram matrices)."""
        z = np.zeros(self.size)
        z[0] = cert.eps
        z[1 : 1 + self.num_l1] = cert.l1
        for n in self.free_names:
            N = gram_factor(cert.grams[n])
            z[self.slices[n]] = N[np.tril_indices(self.sizes[n])]
        fixed = np.concatenate(
            [cert.grams[n].reshape(-1, order="F") for n in self.fixed_names]
        ) if self.fixed_names else np.zeros(0)
        return z, fixed

    def unpack(self, z: NDArray[np.float64], fixed: NDArray[np.float64]) -> GramCertificate:
        """The :class:`GramCertificate` of a decision vector (Grams ``N N^T``)."""
        grams = {}
        for n in self.free_names:
            N = np.zeros((self.sizes[n],) * 2)
            N[np.tril_indices(self.sizes[n])] = z[self.slices[n]]
            grams[n] = N @ N.T
        off = 0
        for n in self.fixed_names:
            s = self.sizes[n]
            grams[n] = np.asarray(fixed[off : off + s * s]).reshape(s, s, order="F")
            off += s * s
        return GramCertificate(eps=float(z[0]), l1=np.asarray(z[1 : 1 + self.num_l1]), grams=grams)
