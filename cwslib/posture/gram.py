"""The support-region certificate as casadi equalities with Gram factors, Eq. (5.21).

:func:`gram_factor` factors a PSD Gram matrix ``M = N N^T``; :class:`CasadiSupportCertificate`
writes the coefficient matching of Eq. (5.48) with every Gram matrix ``N N^T``, ``N`` a
decision matrix, so that the certificate becomes smooth equality constraints of the posture
NLP (:mod:`cwslib.posture.nlp`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.posture.certificate import SupportRegionCertificate
from cwslib.posture.layout import SupportCertificateLayout
from cwslib.robots.casadi_model import scatter_sx, sparse_dm

__all__ = ["CasadiSupportCertificate", "gram_factor"]


def gram_factor(M: ArrayLike, kind: str = "triangular") -> NDArray[np.float64]:
    """A factor ``N`` with ``N N^T = M`` of a (numerically) PSD matrix, Eq. (5.21).

    ``M`` is symmetrized and its eigendecomposition ``V Lambda V^T`` clipped to
    ``Lambda >= 0``; ``N = V sqrt(Lambda)`` (``kind="full"``) or the lower-triangular ``L``
    of its LQ factorization ``V sqrt(Lambda) = L Q`` (``kind="triangular"``), so that
    ``L L^T = V Lambda V^T`` exactly (no regularization needed for singular ``M``), with a
    nonnegative diagonal (the Cholesky factor when ``M`` is definite). The thesis takes ``N``
    upper triangular; lower triangular is the same parametrization up to reversing the basis.
    """
    M = np.asarray(M, dtype=float)
    lam, V = np.linalg.eigh(0.5 * (M + M.T))
    F = V * np.sqrt(np.clip(lam, 0.0, None))
    if kind == "full":
        return F
    if kind != "triangular":
        raise ValueError(f"kind must be 'triangular' or 'full', got {kind!r}")
    _, R = np.linalg.qr(F.T)  # F^T = Q R  ->  F = R^T Q^T, R^T lower triangular
    s = np.where(np.diag(R) < 0, -1.0, 1.0)
    return R.T * s


class CasadiSupportCertificate:
    """The certificate Eq. (5.48)-(5.50) as casadi equalities, Grams ``M = N N^T`` (Eq. 5.21).

    The decision vector ``z`` (a casadi ``SX`` symbol, :attr:`z`) stacks ``eps`` (normalized),
    the coefficients of ``l1`` and the entries of every Gram factor ``N`` (lower triangle
    row by row for ``factor="triangular"``, all entries otherwise), in the order ``l2`` (one
    per ray), ``l3``, ``l4`` (one per vertex), ``main``. :meth:`residual` gives the
    coefficient-matching equalities ``coeffs(Eq. 5.48) - G_main vec(N N^T) = 0`` for wrench
    rays, vertices and CoM given as casadi expressions (in the normalized frame).

    Parameters
    ----------
    num_rays : int
        Wrench rays ``v_ij`` of the unbounded contacts.
    num_vertices : int
        Nonzero Minkowski-sum vertices ``vbar_j`` of the bounded contacts (0: Eq. 5.47).
    factor : {"triangular", "full"}
        Parametrization of ``N``.
    degree : int
        Half degree of the multipliers (:class:`SupportCertificateLayout`).
    """

    def __init__(
        self, num_rays: int, num_vertices: int, factor: str = "triangular", degree: int = 1
    ) -> None:
        if factor not in ("triangular", "full"):
            raise ValueError(f"factor must be 'triangular' or 'full', got {factor!r}")
        self.num_rays = int(num_rays)
        self.num_vertices = int(num_vertices)
        self.factor = factor
        self.layout = lay = SupportCertificateLayout(num_vertices > 0, degree)
        self._names = [f"l2_{k}" for k in range(num_rays)]
        if lay.bounded:
            self._names += ["l3"] + [f"l4_{j}" for j in range(num_vertices)]
        self._names.append("main")
        sizes = [lay.mult_size] * (len(self._names) - 1) + [lay.main_size]
        self._sizes = dict(zip(self._names, sizes, strict=True))
        self._nl1 = len(lay.l1_monomials)
        n_entries = [self._entries(n) for n in sizes]
        self.size = 1 + self._nl1 + int(sum(n_entries))
        self.z = ca.SX.sym("z_cert", self.size)
        self.eps = self.z[0]
        self.l1 = self.z[1 : 1 + self._nl1]
        self._slices: dict[str, slice] = {}
        k = 1 + self._nl1
        for name, ne in zip(self._names, n_entries, strict=True):
            self._slices[name] = slice(k, k + ne)
            k += ne
        self._G_mult = sparse_dm(lay.G_mult)
        self._G_main = sparse_dm(lay.G_main)
        self._XG = [sparse_dm(m) for m in lay.XG]
        self._P = sparse_dm(lay.P_norm)

    def _entries(self, n: int) -> int:
        return n * (n + 1) // 2 if self.factor == "triangular" else n * n

    def _index(self, n: int) -> tuple[NDArray, NDArray]:
        if self.factor == "triangular":
            return np.tril_indices(n)
        return np.unravel_index(np.arange(n * n), (n, n))

    def factor_matrix(self, name: str) -> ca.SX:
        """The factor ``N`` of Gram ``name`` as an SX matrix of :attr:`z`."""
        n = self._sizes[name]
        zz = self.z[self._slices[name]]
        rows, cols = self._index(n)
        return scatter_sx(zz, n, rows, cols)

    def diagonal_indices(self, name: str) -> NDArray[np.int64]:
        """Positions in :attr:`z` of the diagonal entries of the factor ``N`` of ``name``."""
        rows, cols = self._index(self._sizes[name])
        return self._slices[name].start + np.flatnonzero(rows == cols)

    def gram_vec(self, name: str) -> ca.SX:
        """``vec(N N^T)`` (column-major) of Gram ``name``."""
        N = self.factor_matrix(name)
        return ca.vec(ca.mtimes(N, N.T))

    def residual(self, rays: ca.SX, vertices: ca.SX | None, r_xy: ca.SX) -> ca.SX:
        """Coefficient residual of Eq. (5.48), one entry per row of the layout
        (:class:`SupportCertificateLayout`).

        Parameters
        ----------
        rays : SX, shape (num_rays, 6)
            ``[e; (p - o)/L x e]`` per row.
        vertices : SX, shape (num_vertices, 6), or None
            Minkowski-sum vertices, forces divided by ``m g``.
        r_xy : SX, shape (2,)
            Normalized horizontal CoM ``(r - o) / L``.
        """
        lay = self.layout
        nm = lay.num_monomials
        t = ca.SX.zeros(nm)
        for row, val in lay.target(r_xy[0], r_xy[1], self.eps):
            t[row] = t[row] + val
        res = t - ca.mtimes(self._P, self.l1)
        if self.num_rays:
            Y = ca.horzcat(*[self.gram_vec(f"l2_{k}") for k in range(self.num_rays)])
            for k in range(6):
                res = res - ca.mtimes(self._XG[k], ca.mtimes(Y, rays[:, k]))
        if lay.bounded:
            res = res - ca.mtimes(self._XG[6], self.gram_vec("l3"))
            Y4 = ca.horzcat(*[self.gram_vec(f"l4_{j}") for j in range(self.num_vertices)])
            for k in range(6):
                res = res - ca.mtimes(self._XG[k], ca.mtimes(Y4, vertices[:, k]))
            res = res - ca.mtimes(self._XG[6], ca.sum2(Y4))
        return res - ca.mtimes(self._G_main, self.gram_vec("main"))

    def pack(self, cert: SupportRegionCertificate) -> NDArray[np.float64]:
        """Initial value of :attr:`z` from an SDP certificate (Gram factors, Eq. 5.21)."""
        z = np.zeros(self.size)
        z[0] = cert.eps / cert.scale
        z[1 : 1 + self._nl1] = cert.l1
        for name in self._names:
            if name not in cert.grams:
                raise ValueError(f"the SDP certificate has no Gram matrix {name!r}")
            N = gram_factor(cert.grams[name], self.factor)
            rows, cols = self._index(self._sizes[name])
            z[self._slices[name]] = N[rows, cols]
        return z

