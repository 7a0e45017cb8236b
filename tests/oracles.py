"""Independent oracles for the cwslib tests.

Nothing here calls cwslib's wrench-set, margin or polygon code: generators are rebuilt from a
contact's public attributes with the thesis formulae, memberships and support points are scipy
(HiGHS) LPs over contact-force multipliers, and :func:`load_hpp` makes the C++ library
hpp-centroidal-dynamics importable inside the pytest process.

hpp-centroidal-dynamics (cmeel wheel) links against libraries in
``<site-packages>/cmeel.prefix/lib`` that are not on the loader path. We preload them with
``ctypes`` in dependency order (found with ``readelf -d``/``ldd``): once a library with a given
soname is loaded, the dynamic loader satisfies later ``DT_NEEDED`` entries with it. The
libraries are loaded ``RTLD_LOCAL`` on purpose: the ``cdd`` extension of pycddlib-standalone
(which cwslib uses) exports its own ``dd_*`` symbols, and a global copy of cmeel's
``libcdd.so.0`` could interpose them.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import os
import site
import sysconfig
from types import ModuleType

import numpy as np
from scipy.optimize import linprog

G0 = 9.81

#: The hpp oracle stance: four foot contacts (normal +z) and two hands (normal -x). Its
#: reference values in tests/test_support_region.py are hpp-centroidal-dynamics 9.0.2
#: robustness values (EQUILIBRIUM_ALGORITHM_LP) and the 12-vertex static support polygon
#: with hpp's 45-degree generators (:func:`hpp_tangent`), on which four independent
#: computations agreed; the tests re-check both against hpp whenever it is importable.
FEET_P_ORACLE = [[0.1, 0.05, 0.0], [0.1, -0.05, 0.0], [-0.1, 0.05, 0.0], [-0.1, -0.05, 0.0]]
HANDS_P_ORACLE = [[0.4, 0.2, 1.0], [0.4, -0.2, 1.0]]

# Dependency order: every library comes after the ones it needs.
_HPP_LIBS = (
    "libboost_container.so.1.90.0",
    "libboost_graph.so.1.90.0",
    "libboost_python311.so.1.90.0",
    "libeigenpy.so",
    "libcdd.so.0",
    "libCoinUtils.so.3",
    "libClp.so.1",
    "libqpOASES.so.3.2",
    "libhpp-centroidal-dynamics.so",
)

_HPP: ModuleType | None = None
_HPP_ERROR: str | None = None


def _cmeel_lib_dirs() -> list[str]:
    roots = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    try:
        roots += site.getsitepackages()
    except AttributeError:  # pragma: no cover - virtualenv without site.getsitepackages
        pass
    dirs = []
    for root in roots:
        d = os.path.join(root, "cmeel.prefix", "lib")
        if os.path.isdir(d) and d not in dirs:
            dirs.append(d)
    return dirs


def _preload(libdir: str) -> None:
    """Load the hpp libraries from ``libdir``; retry the ones whose dependencies were missing."""
    pending = [n for n in _HPP_LIBS if os.path.exists(os.path.join(libdir, n))]
    errors: dict[str, str] = {}
    while pending:
        progress = False
        for name in list(pending):
            try:
                ctypes.CDLL(os.path.join(libdir, name), mode=ctypes.RTLD_LOCAL)
            except OSError as exc:
                errors[name] = str(exc)
                continue
            pending.remove(name)
            progress = True
        if not progress:
            raise ImportError(f"could not preload {pending}: {errors}")


def load_hpp() -> ModuleType:
    """Import ``hpp_centroidal_dynamics`` without LD_LIBRARY_PATH, or raise ImportError."""
    global _HPP, _HPP_ERROR
    if _HPP is not None:
        return _HPP
    if _HPP_ERROR is not None:
        raise ImportError(_HPP_ERROR)
    try:
        import hpp_centroidal_dynamics as hcd  # noqa: F401 (works when the path is already set)
    except ImportError as first:
        problems = [f"plain import: {first}"]
        hcd = None
        for libdir in _cmeel_lib_dirs():
            try:
                _preload(libdir)
                import hpp_centroidal_dynamics as hcd
                break
            except ImportError as exc:
                problems.append(f"{libdir}: {exc}")
        if hcd is None:
            _HPP_ERROR = "hpp_centroidal_dynamics not importable: " + "; ".join(problems)
            raise ImportError(_HPP_ERROR) from None
    _HPP = hcd
    return hcd


def require_hpp() -> ModuleType:
    """:func:`load_hpp`, or skip the calling test with the reason."""
    import pytest

    try:
        return load_hpp()
    except ImportError as exc:
        pytest.skip(f"hpp-centroidal-dynamics oracle unavailable: {exc}")


def hpp_tangent(normal) -> np.ndarray:
    """Tangent for ``cwslib.Contact`` that reproduces hpp's generators.

    hpp-centroidal-dynamics puts generator k at angle ``pi/4 + k pi/2`` in the frame
    ``T1 = n x y``, ``T2 = n x T1`` (checked in test_support_region against its robustness
    values). cwslib puts edge 0 along the tangent and edge 1 along ``n x tangent``, so the
    tangent is ``(T1 + T2)/sqrt(2)``.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    t1 = np.cross(n, [0.0, 1.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    return (t1 + t2) / math.sqrt(2.0)


def hpp_equilibrium(positions, normals, mu, mass, num_gen=4, name="oracle"):
    """An hpp ``Equilibrium`` with the given contacts (LP algorithm; LP2 is unreliable)."""
    hcd = require_hpp()
    eq = hcd.Equilibrium(name, float(mass), int(num_gen))
    P = np.asarray(positions, dtype=float)
    N = np.asarray(normals, dtype=float)
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    ok = eq.setNewContacts(P, N, float(mu), hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_LP)
    assert ok, "hpp setNewContacts failed"
    return eq


# --------------------------------------------------------------------------------------------
# Own rigid-body helpers (not cwslib.geometry)
# --------------------------------------------------------------------------------------------


def cross_matrix(x) -> np.ndarray:
    x1, x2, x3 = np.asarray(x, dtype=float)
    return np.array([[0.0, -x3, x2], [x3, 0.0, -x1], [-x2, x1, 0.0]])


def transform(x, R=None) -> np.ndarray:
    """``[f; tau]`` at point x in a frame rotated by R -> the wrench about the origin."""
    R = np.eye(3) if R is None else np.asarray(R, dtype=float)
    T = np.zeros((6, 6))
    T[:3, :3] = R
    T[3:, 3:] = R
    T[3:, :3] = cross_matrix(x) @ R
    return T


def minus_gravity_wrench(mass, com) -> np.ndarray:
    """``-w_g``: the contact wrench that balances gravity with the CoM at ``com``."""
    f = np.array([0.0, 0.0, mass * G0])
    return np.concatenate([f, np.cross(np.asarray(com, dtype=float), f)])


def rotation_from_quaternion(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


# --------------------------------------------------------------------------------------------
# Generators from the thesis formulae
# --------------------------------------------------------------------------------------------


def contact_frame(normal, tangent=None):
    """(t1, t2, n): n unit, t1 = tangent (default world x, y when n is near x) projected."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    if tangent is None:
        tangent = [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0]
    t = np.asarray(tangent, dtype=float)
    t1 = t - t.dot(n) * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1), n


def cone_edges(normal, mu, num_edges, tangent=None) -> np.ndarray:
    """Unit edges ``(n + mu (cos t t1 + sin t t2)) / sqrt(1 + mu^2)``, t = 2 pi k / N (Eq. 3.2)."""
    t1, t2, n = contact_frame(normal, tangent)
    out = []
    for k in range(num_edges):
        t = 2.0 * math.pi * k / num_edges
        e = n + mu * (math.cos(t) * t1 + math.sin(t) * t2)
        out.append(e / math.sqrt(1.0 + mu * mu))
    return np.array(out)


def generators(contacts):
    """Wrench generators as columns (scaled by max_force) and bounded contacts' column ranges."""
    cols, groups, start = [], [], 0
    for c in contacts:
        E = cone_edges(c.normal, c.mu, c.num_edges, c.tangent)
        scale = 1.0 if c.max_force is None else c.max_force
        for e in E:
            cols.append(scale * np.concatenate([e, np.cross(c.position, e)]))
        if c.max_force is not None:
            groups.append((start, start + len(E)))
        start += len(E)
    return np.array(cols).T, groups


def _bound_rows(groups, n, extra):
    if not groups:
        return None, None
    A = np.zeros((len(groups), n + extra))
    for k, (s, e) in enumerate(groups):
        A[k, s:e] = 1.0
    return A, np.ones(len(groups))


def lp_member(contacts, wrench, tol=1e-7) -> bool:
    """Own LP: is ``wrench`` a non-negative combination of the generators (Eq. 3.8)?"""
    V, groups = generators(contacts)
    n = V.shape[1]
    w = np.asarray(wrench, dtype=float)
    scale = max(1.0, float(np.abs(w).max()))
    A_eq = np.hstack([V, np.eye(6), -np.eye(6)]) / scale
    c = np.concatenate([np.zeros(n), np.ones(12)])
    A_ub, b_ub = _bound_rows(groups, n, 12)
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=w / scale, bounds=(0, None),
                  method="highs")
    assert res.status == 0, res.message
    return bool(res.fun <= tol)


def ray_shoot(contacts, w0, d) -> float:
    """Own LP: ``max t`` with ``w0 + t d`` in the CWS (``inf`` if unbounded)."""
    V, groups = generators(contacts)
    n = V.shape[1]
    scale = max(1.0, float(np.abs(w0).max()))
    A_eq = np.hstack([V, -np.asarray(d, dtype=float)[:, None]]) / scale
    A_ub, b_ub = _bound_rows(groups, n, 1)
    bounds = [(0, None)] * n + [(None, None)]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=np.asarray(w0) / scale,
                  bounds=bounds, method="highs")
    if res.status == 3:
        return math.inf
    assert res.status == 0, res.message
    return float(res.x[-1])


def lp_support_polygon(contacts, mass, tol=1e-9, max_iter=200) -> np.ndarray:
    """Own static support region (Bretl-Lall iterative projection), CCW vertices."""
    V, groups = generators(contacts)
    n = V.shape[1]
    mg = mass * G0
    A_eq = np.hstack([V, np.zeros((6, 2))])
    A_eq[3, n + 1] = -mg  # torque_x = mg r_y
    A_eq[4, n] = mg  # torque_y = -mg r_x
    b_eq = np.array([0.0, 0.0, mg, 0.0, 0.0, 0.0])
    A_ub, b_ub = _bound_rows(groups, n, 2)
    bounds = [(0, None)] * n + [(None, None)] * 2

    def support(direction):
        c = np.concatenate([np.zeros(n), -np.asarray(direction, dtype=float)])
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq / mg, b_eq=b_eq / mg, bounds=bounds,
                      method="highs")
        if res.status == 3:
            raise OverflowError("unbounded support region")
        assert res.status == 0, res.message
        return res.x[n:]

    pts = [support((math.cos(t), math.sin(t))) for t in (0.0, 2.1, 4.2)]
    poly = ccw(np.array(pts))
    for _ in range(max_iter):
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            e = b - a
            if np.linalg.norm(e) < 1e-12:
                continue
            nrm = np.array([e[1], -e[0]]) / np.linalg.norm(e)
            p = support(nrm)
            if nrm @ (p - a) > tol:
                poly = ccw(np.vstack([poly, p]))
                break
        else:
            return simplify_polygon(poly)
    raise RuntimeError("iterative projection did not converge")


# --------------------------------------------------------------------------------------------
# Polygons
# --------------------------------------------------------------------------------------------


def ccw(V) -> np.ndarray:
    V = np.asarray(V, dtype=float)
    c = V.mean(axis=0)
    return V[np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))]


def shoelace(V) -> float:
    V = np.asarray(V, dtype=float)
    x, y = V[:, 0], V[:, 1]
    return 0.5 * float(x @ np.roll(y, -1) - y @ np.roll(x, -1))


def simplify_polygon(V, tol=1e-7) -> np.ndarray:
    """CCW polygon without duplicate or collinear vertices."""
    V = ccw(V)
    changed = True
    while changed and len(V) > 3:
        changed = False
        for i in range(len(V)):
            a, p, b = V[i - 1], V[i], V[(i + 1) % len(V)]
            e = b - a
            L = np.linalg.norm(e)
            d = p - a
            dist = np.linalg.norm(d) if L < 1e-12 else abs(e[0] * d[1] - e[1] * d[0]) / L
            if dist < tol or np.linalg.norm(p - a) < tol:
                V = np.delete(V, i, axis=0)
                changed = True
                break
    return V


def same_vertex_sets(V1, V2, tol=1e-6) -> bool:
    V1, V2 = np.asarray(V1), np.asarray(V2)
    if len(V1) != len(V2):
        return False
    D = np.linalg.norm(V1[:, None, :] - V2[None, :, :], axis=2)
    return bool(np.all(D.min(axis=1) < tol) and np.all(D.min(axis=0) < tol))


def inside_convex_polygon(V, p) -> float:
    """Min over CCW edges of the signed distance of p to the edge line (positive inside)."""
    V = np.asarray(V, dtype=float)
    A, B = V, np.roll(V, -1, axis=0)
    d = B - A
    out = np.stack([d[:, 1], -d[:, 0]], axis=1) / np.linalg.norm(d, axis=1)[:, None]
    return float(np.min(np.einsum("ij,ij->i", A - np.asarray(p), out)))


# --------------------------------------------------------------------------------------------
# Closed-form wrench cone of a rectangular foot (Caron, Pham, Nakamura, ICRA 2015)
# --------------------------------------------------------------------------------------------


def rectangle_cwc(X, Y, mu) -> np.ndarray:
    """16 rows U with ``U w <= 0`` (w = [f; tau] at the rectangle's centre, z normal).

    Half-sizes X, Y; friction pyramid ``|f_x|, |f_y| <= mu f_z`` at every corner.
    """
    rows = [
        [1, 0, -mu, 0, 0, 0],
        [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
        [0, 0, -Y, 1, 0, 0],
        [0, 0, -Y, -1, 0, 0],
        [0, 0, -X, 0, 1, 0],
        [0, 0, -X, 0, -1, 0],
    ]
    for s1, s2 in itertools.product((1.0, -1.0), repeat=2):
        # tau_min <= tau_z: -mu(X+Y) fz + |Y fx - mu tx| + |X fy - mu ty| - tz <= 0
        rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1.0])
        # tau_z <= tau_max: tz + |Y fx + mu tx| + |X fy + mu ty| - mu(X+Y) fz <= 0
        rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1.0])
    return np.array(rows, dtype=float)


# --------------------------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------------------------


def scene_arrays(rng: np.random.Generator, num_hands: int | None = None):
    """A random non-coplanar stance: four tilted foot contacts and one or two wall contacts.

    The hands touch one wall (opposing hands could squeeze, making the CWS all of R^6,
    which is exercised separately in test_wrench_set). Normals stay away from +-y (hpp's
    frame T1 = n x y is undefined there). Returns ``(positions, normals, mu)``.
    """
    P, N = [], []
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            P.append([sx * rng.uniform(0.08, 0.15), sy * rng.uniform(0.04, 0.12),
                      rng.uniform(0.0, 0.1)])
            n = np.array([0.0, 0.0, 1.0]) + 0.25 * rng.uniform(-1, 1, 3) * [1, 1, 0]
            N.append(n / np.linalg.norm(n))
    if num_hands is None:
        num_hands = int(rng.integers(1, 3))
    side = rng.choice([-1.0, 1.0])  # one wall, in front (normal -x) or behind (normal +x)
    for _ in range(num_hands):
        P.append([side * rng.uniform(0.3, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.7, 1.2)])
        n = np.array([-side, 0.0, 0.0]) + 0.3 * rng.uniform(-1, 1, 3)
        N.append(n / np.linalg.norm(n))
    mu = float(rng.uniform(0.4, 0.9))
    return np.array(P), np.array(N), mu


def make_contacts(P, N, mu, tangents=None, **kw):
    """cwslib contacts from arrays; ``tangents`` a function of the normal (e.g. hpp_tangent)."""
    import cwslib

    return [
        cwslib.Contact(p, n, mu, tangent=None if tangents is None else tangents(n), **kw)
        for p, n in zip(P, N, strict=True)
    ]
