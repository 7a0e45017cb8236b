"""Chapter 3 pipeline: the contact wrench set, its margin and the SOS lower bound.

``python -m experiments.cws`` (dvc stage ``cws``) writes ``results/cws/``:

- Fig. 3-4: on flat ground with large friction, the slice of the CWS through the gravity
  wrench equals the support region after scaling (vertex distance reported).
- Fig. 3-5: a 2-D slice of a non-coplanar CWS (feet on two tilted blocks, a hand on a wall)
  with the desired wrench and the margin ellipse.
- ``tables/margins.csv``: per contact set, ``cws_margin`` (Eq. 4.8), the SOS lower bound
  (Eq. 5.19), the second-order-cone bracket and its SOS bound (Eq. 5.20), and
  ``support_region_margin`` (Eq. 5.45) against an independent LP computation.
- ``tables/contacts.csv``: every contact of every set (the public contract for re-checks).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from cwslib import (
    GRAVITY,
    CWSError,
    DegenerateWrenchSetError,
    UnboundedRegionError,
    contact_wrench_set,
    cws_margin,
    cws_slice,
    sos_cws_margin_lower_bound,
    support_region,
    support_region_margin,
    wrench_transform,
)
from cwslib.checks import support_region_lp
from cwslib.contact_sets import (
    contacts_table_rows,
    random_contact_set,
    rectangle_contacts,
    rpy_to_rotation,
)
from cwslib.contacts import Contact
from cwslib.geometry import random_rotation
from cwslib.margin import disturbance_metric
from cwslib.polygon import polygon_signed_distance
from experiments.app import launch, run_app
from experiments.config import Check, at_least, nonnegative, positive, positive_definite
from experiments.io import ResultWriter, progress, stage

__all__ = ["CwsConfig", "run"]


# ----------------------------------------------------------------------------- config
@dataclass
class ContactsConfig:
    """Friction model of the non-coplanar contact sets."""

    mu: float = 0.7
    num_edges: int = 4
    hand_max_force: float = 200.0

    def checks(self) -> list[Check]:
        return [
            ("mu", lambda: self.mu >= 0, f"friction coefficient must be >= 0, got {self.mu}"),
            *at_least(self, 3, "num_edges"),
            *positive(self, "hand_max_force"),
        ]


@dataclass
class FootConfig:
    """Rectangular sole (half sizes, metres)."""

    half_length: float = 0.1
    half_width: float = 0.05

    def checks(self) -> list[Check]:
        return positive(self, "half_length", "half_width")


@dataclass
class Fig34Config:
    """Flat ground, large friction: CWS slice vs support region."""

    mu: float = 10.0
    left_foot: list[float] = field(default_factory=lambda: [0.0, 0.12])
    right_foot: list[float] = field(default_factory=lambda: [0.15, -0.12])

    def checks(self) -> list[Check]:
        return [
            ("mu", lambda: self.mu >= 0, f"friction coefficient must be >= 0, got {self.mu}"),
            ("left_foot", lambda: len(self.left_foot) == 2, "must be [x, y]"),
            ("right_foot", lambda: len(self.right_foot) == 2, "must be [x, y]"),
        ]


@dataclass
class Fig35Config:
    """Feet on two tilted blocks and a hand on a wall; the wrench and the slice plane."""

    left_block: list[float] = field(default_factory=lambda: [0.0, 0.12, 0.2])
    right_block: list[float] = field(default_factory=lambda: [0.35, -0.12, 0.35])
    block_pitch_deg: float = 15.0
    hand: list[float] = field(default_factory=lambda: [0.6, 0.25, 1.1])
    hand_normal: list[float] = field(default_factory=lambda: [-1.0, 0.0, 0.0])
    com: list[float] = field(default_factory=lambda: [0.2, 0.0, 1.0])
    com_acc: list[float] = field(default_factory=lambda: [0.5, 0.0, 0.0])
    slice_axes: list[int] = field(default_factory=lambda: [0, 4])

    def checks(self) -> list[Check]:
        return [
            ("slice_axes", lambda: len(self.slice_axes) == 2
             and all(0 <= a < 6 for a in self.slice_axes)
             and self.slice_axes[0] != self.slice_axes[1],
             f"must be two distinct wrench indices in 0..5, got {self.slice_axes}"),
            ("com", lambda: len(self.com) == 3, "must be [x, y, z]"),
            ("com_acc", lambda: len(self.com_acc) == 3, "must be [x, y, z]"),
            ("hand", lambda: len(self.hand) == 3, "must be [x, y, z]"),
            ("hand_normal", lambda: len(self.hand_normal) == 3 and any(self.hand_normal),
             "must be a non-zero [x, y, z]"),
        ]


@dataclass
class TableConfig:
    """The comparison table over contact sets."""

    num_random_sets: int = 20
    min_contacts: int = 3
    max_contacts: int = 5
    soc_max_edges: int = 32
    soc_rtol: float = 0.01
    sos_refine_soc: bool = True

    def checks(self) -> list[Check]:
        return [
            *nonnegative(self, "num_random_sets"),
            *at_least(self, 2, "min_contacts"),
            ("max_contacts", lambda: self.max_contacts >= self.min_contacts,
             "must be >= min_contacts"),
            *at_least(self, 8, "soc_max_edges"),
            *positive(self, "soc_rtol"),
        ]


@dataclass
class CwsConfig:
    """Chapter-3 pipeline configuration (``conf/cws/config.yaml``)."""

    out_dir: str = "results/cws"
    seed: int = 0
    mass: float = 90.27  # TALOS (talos_reduced, free-flyer) mass, kg
    Q_w: list[list[float]] | None = None  # disturbance metric, identity when null
    contacts: ContactsConfig = field(default_factory=ContactsConfig)
    foot: FootConfig = field(default_factory=FootConfig)
    fig3_4: Fig34Config = field(default_factory=Fig34Config)
    fig3_5: Fig35Config = field(default_factory=Fig35Config)
    table: TableConfig = field(default_factory=TableConfig)

    def checks(self) -> list[Check]:
        return [
            *positive(self, "mass"),
            ("Q_w", lambda: self.Q_w is None or positive_definite(self.Q_w),
             "must be a symmetric positive definite 6x6 matrix (or null)"),
            ("Q_w", lambda: self.Q_w is None or np.shape(self.Q_w) == (6, 6), "must be 6x6"),
        ]


cs = ConfigStore.instance()
cs.store(name="cws_schema", node=CwsConfig)


# ----------------------------------------------------------------------------- scenes
def fig3_4_contacts(cfg: CwsConfig) -> list[Contact]:
    """Two flat feet (double support) with large friction."""
    out: list[Contact] = []
    for xy in (cfg.fig3_4.left_foot, cfg.fig3_4.right_foot):
        out += rectangle_contacts([*xy, 0.0], np.eye(3), cfg.foot.half_length,
                                  cfg.foot.half_width, cfg.fig3_4.mu, cfg.contacts.num_edges)
    return out


def blocks_hand_contacts(cfg: CwsConfig, hands: int = 1) -> list[Contact]:
    """Feet on two blocks pitched +-block_pitch, plus ``hands`` bounded hand contacts."""
    f = cfg.fig3_5
    pitch = np.deg2rad(f.block_pitch_deg)
    c = cfg.contacts
    out = rectangle_contacts(f.left_block, rpy_to_rotation(0, pitch, 0), cfg.foot.half_length,
                             cfg.foot.half_width, c.mu, c.num_edges)
    out += rectangle_contacts(f.right_block, rpy_to_rotation(0, -pitch, 0),
                              cfg.foot.half_length, cfg.foot.half_width, c.mu, c.num_edges)
    hand = np.asarray(f.hand, dtype=float)
    normal = np.asarray(f.hand_normal, dtype=float)
    out.append(Contact(hand, normal, c.mu, c.num_edges, c.hand_max_force))
    if hands == 2:  # the mirror hand on the opposite wall
        mirror = hand * np.array([1.0, -1.0, 1.0])
        out.append(Contact(mirror, normal * np.array([1.0, -1.0, 1.0]), c.mu, c.num_edges,
                           c.hand_max_force))
    return out


def quadruped_contacts(cfg: CwsConfig) -> list[Contact]:
    """Four point feet on stones whose tops tilt 20 degrees outwards (Solo-12 sized)."""
    out = []
    for sx in (1, -1):
        for sy in (1, -1):
            tilt = np.deg2rad(20.0)
            n = np.array([-sx * np.sin(tilt) / np.sqrt(2), -sy * np.sin(tilt) / np.sqrt(2),
                          np.cos(tilt)])
            out.append(Contact([0.19 * sx, 0.15 * sy, 0.02 * sx * sy], n, cfg.contacts.mu,
                               cfg.contacts.num_edges))
    return out


def desired_wrench(mass: float, com: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """``hdot - w_g`` with zero rate of centroidal angular momentum (Eq. 4.5)."""
    f = mass * (np.asarray(acc, dtype=float) - GRAVITY)
    return np.concatenate([f, np.cross(com, f)])


def random_sets(cfg: CwsConfig, rng: np.random.Generator) -> list[tuple[str, list, np.ndarray]]:
    """Random non-coplanar sets with a CoM strictly inside their support region."""
    out = []
    t = cfg.table
    attempts = 0
    while len(out) < t.num_random_sets:
        attempts += 1
        if attempts > 100 * max(1, t.num_random_sets):
            raise CWSError("could not draw random contact sets with a bounded support region")
        n = int(rng.integers(t.min_contacts, t.max_contacts + 1))
        contacts = random_contact_set(rng, n, num_edges=cfg.contacts.num_edges)
        try:
            poly = support_region(contacts, cfg.mass)
        except (DegenerateWrenchSetError, UnboundedRegionError, CWSError):
            continue
        w = rng.dirichlet(np.ones(len(poly)))
        xy = 0.5 * poly.mean(axis=0) + 0.5 * (w @ poly)
        out.append((f"random_{len(out):02d}", contacts, np.array([*xy, 0.8])))
    return out


# ----------------------------------------------------------------------------- stages
def _socify(contacts: list[Contact]) -> list[Contact]:
    """Second-order cones for the unbounded contacts (bounded ones stay polytopes)."""
    return [c if c.is_bounded else Contact(c.position, c.normal, c.mu, None, None, c.tangent)
            for c in contacts]


def evaluate_set(cfg: CwsConfig, name: str, contacts: list[Contact], com: np.ndarray,
                 acc: np.ndarray, rng: np.random.Generator) -> dict:
    """Every margin of one contact set, plus independent checks."""
    Q = None if cfg.Q_w is None else np.asarray(cfg.Q_w, dtype=float)
    w = desired_wrench(cfg.mass, com, acc)
    row: dict = {"set": name, "n_contacts": len(contacts), "mass": cfg.mass}
    row.update({f"com_{k}": v for k, v in zip("xyz", com, strict=True)})
    row.update({f"w_{k}": v for k, v in zip(("fx", "fy", "fz", "tx", "ty", "tz"), w,
                                             strict=True)})
    t0 = time.perf_counter()
    cws = contact_wrench_set(contacts, cache=False)
    row["hrep_time_s"] = time.perf_counter() - t0
    row["cws_facets"] = cws.num_facets
    row["margin"] = cws_margin(contacts, w, com, Q)
    sos = sos_cws_margin_lower_bound(contacts, w, com, Q)
    row["sos_eps"] = sos.eps
    row["sos_time_s"] = sos.solve_time_s
    row["sos_gap_rel"] = (row["margin"] - sos.eps) / abs(row["margin"])
    soc = _socify(contacts)
    bracket = cws_margin(soc, w, com, Q, soc_rtol=cfg.table.soc_rtol,
                         soc_max_edges=cfg.table.soc_max_edges)
    row["soc_lower"], row["soc_upper"], row["soc_num_edges"] = bracket
    if not any(c.is_bounded for c in contacts):
        sos_soc = sos_cws_margin_lower_bound(soc, w, com, Q, refine=cfg.table.sos_refine_soc)
        row["sos_soc_eps"] = sos_soc.eps
        row["sos_soc_sdps"] = sos_soc.num_sdp
    else:
        row["sos_soc_eps"] = np.nan  # Eq. (5.20) has no bounded second-order cones
        row["sos_soc_sdps"] = 0
    row["support_margin"] = support_region_margin(contacts, cfg.mass, com)
    lp_poly = support_region_lp(contacts, cfg.mass)
    row["support_margin_lp"] = polygon_signed_distance(lp_poly, com[:2])
    row["support_margin_abs_error"] = abs(row["support_margin"] - row["support_margin_lp"])
    # frame invariance (Eq. 3.14) under a random rigid motion (Q_w = I is rotation invariant)
    R, x = random_rotation(rng), rng.uniform(-1.0, 1.0, 3)
    moved = [c.transformed(R, x) for c in contacts]
    T = wrench_transform(x, R)
    Rb = np.kron(np.eye(2), R)
    Qm = None if Q is None else Rb @ Q @ Rb.T
    row["margin_moved"] = cws_margin(moved, T @ w, R @ com + x, Qm)
    row["frame_invariance_rel"] = abs(row["margin_moved"] - row["margin"]) / abs(row["margin"])
    return row


def fig3_4(cfg: CwsConfig, writer: ResultWriter) -> dict:
    """Slice of the CWS through the gravity wrench vs the support region (Fig. 3-4)."""
    contacts = fig3_4_contacts(cfg)
    mg = cfg.mass * float(-GRAVITY[2])
    cws = contact_wrench_set(contacts)
    gravity = np.array([0.0, 0.0, mg, 0.0, 0.0, 0.0])  # -w_g at a CoM above the origin
    slc = cws_slice(cws, gravity, np.eye(6)[3], np.eye(6)[4])  # (tau_x, tau_y)
    scaled = np.stack([-slc[:, 1] / mg, slc[:, 0] / mg], axis=1)  # ZMP = (-tau_y, tau_x)/mg
    from scipy.spatial import ConvexHull

    pts = np.array([c.position[:2] for c in contacts])
    hull = pts[ConvexHull(pts).vertices]
    d = np.linalg.norm(scaled[:, None, :] - hull[None, :, :], axis=2)
    err = max(d.min(axis=1).max(), d.min(axis=0).max())  # Hausdorff distance of the vertices
    writer.table("fig3_4_slice", pd.DataFrame({"tau_x": slc[:, 0], "tau_y": slc[:, 1],
                                               "x": scaled[:, 0], "y": scaled[:, 1]}))
    writer.table("fig3_4_support", pd.DataFrame({"x": hull[:, 0], "y": hull[:, 1]}))
    return {"fig3_4_max_vertex_error_m": float(err),
            "fig3_4_slice_vertices": len(slc), "fig3_4_hull_vertices": len(hull)}


def fig3_5(cfg: CwsConfig, writer: ResultWriter) -> dict:
    """2-D slice of the non-coplanar CWS with the desired wrench and margin ellipse."""
    f = cfg.fig3_5
    contacts = blocks_hand_contacts(cfg)
    com = np.asarray(f.com, dtype=float)
    w = desired_wrench(cfg.mass, com, np.asarray(f.com_acc, dtype=float))
    cws = contact_wrench_set(contacts)
    Q = None if cfg.Q_w is None else np.asarray(cfg.Q_w, dtype=float)
    eps = cws_margin(contacts, w, com, Q)
    if eps <= 0:
        raise CWSError(f"fig3_5: the desired wrench is outside the CWS (margin {eps:.4g})")
    names = ["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"]
    # (a) the plane of the two most binding facets, in disturbance units: w = w0 + s u1 + t u2
    #     with u1, u2 S^-1-orthonormal, so the margin ellipsoid's section is the circle eps.
    S = disturbance_metric(com, Q)
    slack = (cws.b - cws.A @ w) / np.sqrt(np.einsum("ij,jk,ik->i", cws.A, S, cws.A))
    k1, k2 = np.argsort(slack)[:2]
    Sinv = np.linalg.inv(S)
    u1 = S @ cws.A[k1]
    u1 /= np.sqrt(u1 @ Sinv @ u1)
    u2 = S @ cws.A[k2]
    u2 -= (u2 @ Sinv @ u1) * u1
    u2 /= np.sqrt(u2 @ Sinv @ u2)
    binding = cws_slice(cws, w, u1, u2)
    # (b) a plane of two wrench axes; the ellipsoid section is {x : x^T E x <= eps^2}
    i, j = f.slice_axes
    D = np.eye(6)[:, [i, j]]
    slc = cws_slice(cws, w, D[:, 0], D[:, 1])
    E = D.T @ Sinv @ D
    theta = np.linspace(0, 2 * np.pi, 200)
    circle = np.stack([np.cos(theta), np.sin(theta)])
    ell = eps * (np.linalg.cholesky(np.linalg.inv(E)) @ circle).T
    writer.table("fig3_5_binding_slice", pd.DataFrame({"s": binding[:, 0], "t": binding[:, 1]}))
    writer.table("fig3_5_binding_circle", pd.DataFrame({"s": eps * circle[0],
                                                        "t": eps * circle[1]}))
    writer.table("fig3_5_slice", pd.DataFrame({"s": slc[:, 0], "t": slc[:, 1]}))
    writer.table("fig3_5_ellipse", pd.DataFrame({"s": ell[:, 0], "t": ell[:, 1]}))
    writer.table("fig3_5_wrench", pd.DataFrame(
        {"axis": names, "value": w, "in_slice": [k in (i, j) for k in range(6)]}))
    touch = polygon_signed_distance(binding, [0.0, 0.0])
    return {"fig3_5_margin": float(eps), "fig3_5_facets": cws.num_facets,
            "fig3_5_circle_to_boundary_rel": float(abs(touch - eps) / eps)}


def collect_sets(cfg: CwsConfig, rng: np.random.Generator) -> list[tuple[str, list, np.ndarray]]:
    """Named non-coplanar sets plus random ones."""
    named = [
        ("flat_double_support", fig3_4_contacts(cfg), np.array([0.07, 0.0, 0.9])),
        ("blocks_hand", blocks_hand_contacts(cfg), np.asarray(cfg.fig3_5.com, dtype=float)),
        ("blocks_two_hands", blocks_hand_contacts(cfg, hands=2),
         np.asarray(cfg.fig3_5.com, dtype=float)),
        ("quadruped_stones", quadruped_contacts(cfg), np.array([0.02, -0.01, 0.25])),
    ]
    return named + random_sets(cfg, rng)


def run(cfg: CwsConfig, writer: ResultWriter) -> dict:
    """All chapter-3 computations; returns the flat metrics."""
    rng = np.random.default_rng(cfg.seed)
    metrics: dict = {"mass_kg": cfg.mass}
    with stage("fig3_4"):
        metrics.update(fig3_4(cfg, writer))
    with stage("fig3_5"):
        metrics.update(fig3_5(cfg, writer))
    with stage("contact_sets"):
        sets = collect_sets(cfg, rng)
    rows, contact_rows = [], []
    for name, contacts, com in progress(sets, "cws table"):
        with stage(f"table/{name}"):
            acc = np.zeros(3)
            rows.append(evaluate_set(cfg, name, contacts, com, acc, rng))
            contact_rows += contacts_table_rows(contacts, set=name)
    table = pd.DataFrame(rows)
    writer.table("margins", table)
    writer.table("contacts", pd.DataFrame(contact_rows))
    inside = table[table["margin"] > 0]
    metrics.update({
        "n_sets": len(table),
        "sos_gap_max_rel": float(inside["sos_gap_rel"].max()),
        "sos_gap_median_rel": float(inside["sos_gap_rel"].median()),
        "sos_excess_max_rel": float(max(0.0, -inside["sos_gap_rel"].min())),
        "sos_time_median_s": float(table["sos_time_s"].median()),
        "hrep_time_median_s": float(table["hrep_time_s"].median()),
        "soc_bracket_max_rel_width": float(
            ((table["soc_upper"] - table["soc_lower"]) / table["soc_upper"].abs()).max()),
        "sos_soc_above_upper_max": float(
            (table["sos_soc_eps"] - table["soc_upper"]).max(skipna=True)),
        # informative: the inscribed end is itself a lower bound, so SOS may lie above it
        "sos_soc_above_lower_max": float(
            (table["sos_soc_eps"] - table["soc_lower"]).max(skipna=True)),
        "oracle_max_abs_error": float(table["support_margin_abs_error"].max()),
        "frame_invariance_max_rel": float(table["frame_invariance_rel"].max()),
    })
    with stage("figures"):
        from experiments.plots.cws import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/cws", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "cws")


if __name__ == "__main__":
    launch(main)
