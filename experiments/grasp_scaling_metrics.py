"""The scalability points of :mod:`experiments.grasp_scaling` collected for the grasp
pipeline (Sec. 5.3.5, Fig. 5-9 to 5-11): where the sweeps' records are, the table of all of
them (``scaling.csv``) and their trends as flat metrics (``scaling.*``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from experiments.config import Check, ConfigError
from experiments.grasp_common import point_path, sweep_grid
from experiments.provenance import is_provenance
from experiments.trends import fit_trend, loglog_slope, relative_trend

__all__ = ["ScalingCollectConfig", "collect_scaling", "find_point", "scaling_metrics"]


@dataclass
class ScalingCollectConfig:
    """Where the scalability points of ``experiments.grasp_scaling`` are read from."""

    enabled: bool = True
    #: ``results/grasp_scaling`` (the dvc stage's sweeps), or a multirun folder
    #: (``multirun/grasp_scaling``): :func:`find_point`
    points_dir: str = "results/grasp_scaling"
    sweeps: list[str] = field(default_factory=lambda: ["contacts", "facets"])

    def checks(self) -> list[Check]:
        return [("sweeps", lambda: set(self.sweeps) <= {"contacts", "facets"},
                 f"contacts and/or facets, got {self.sweeps}")]



def find_point(points_dir: str | Path, sweep: str, num_contacts: int, num_facets: int,
               seed: int) -> Path:
    """The record of a sweep point under ``points_dir``: where a sweep with
    ``out_dir=<points_dir>`` wrote it, else the newest one a multirun wrote into its job
    folders below ``points_dir`` (``<date>/<job>/results/grasp_scaling/<sweep>/...``); the
    direct path when there is none."""
    path = point_path(points_dir, sweep, num_contacts, num_facets, seed)
    if path.exists():
        return path
    found = Path(points_dir).glob(f"**/results/grasp_scaling/{sweep}/{path.name}")
    return max(found, key=lambda p: p.stat().st_mtime, default=path)


def collect_scaling(cfg: ScalingCollectConfig) -> pd.DataFrame:
    """The points of the configured sweeps (:func:`find_point`), in grid order (a missing
    point is an error that names the multirun command to run)."""
    rows = []
    for sweep in cfg.sweeps:
        for c, f, s in sweep_grid(sweep):
            path = find_point(cfg.points_dir, sweep, c, f, s)
            if not path.exists():
                raise ConfigError("scaling.points_dir", f"no point {path}: run `python -m "
                                  f"experiments.grasp_scaling --multirun +sweep={sweep}` (or "
                                  f"`dvc repro grasp_scaling`), or set scaling.enabled=false")
            point = json.loads(Path(path).read_text())
            rows.append({k: v for k, v in point.items()
                         if not is_provenance(k) or k == "run.git_rev"})
    return pd.DataFrame(rows)


def scaling_metrics(df: pd.DataFrame) -> dict:
    """Fig. 5-9 to 5-11 in numbers. The time per SDP (a property of the SDP's size) is
    averaged over every point; SDP calls are counted over the points whose synthesis
    converged (the success rate is reported beside them)."""
    out: dict = {}
    out["scaling.points"] = len(df)
    out["scaling.success_rate"] = float(df["success"].mean()) if len(df) else 0.0
    c = df[df["sweep"] == "contacts"]
    if c["num_contacts"].nunique() >= 2:
        g = c.groupby("num_contacts")
        n, t = np.array(g.size().index, float), g["time_per_sdp_s"].mean().to_numpy()
        slope, icpt = np.polyfit(n, t, 1)
        resid = t - (slope * n + icpt)
        out["scaling.contacts_time_slope_s"] = float(slope)
        out["scaling.contacts_time_r2"] = float(1 - resid @ resid / np.sum((t - t.mean())**2))
        out["scaling.contacts_success_rate"] = float(c["success"].mean())
        calls = c[c["success"]].groupby("num_contacts")["num_sdp"].median().to_numpy()
        if calls.size:
            out["scaling.contacts_sdp_calls_median_min"] = float(calls.min())
            out["scaling.contacts_sdp_calls_median_max"] = float(calls.max())
            out["scaling.contacts_sdp_calls_ratio"] = float(calls.max() / calls.min())
        out["scaling.contacts_max_psd_size"] = int(c["max_psd_size"].max())
        out["scaling.contacts_max_psd_size_min"] = int(c["max_psd_size"].min())
        out.update(_contacts_trends(c))
    f = df[df["sweep"] == "facets"]
    if f["num_facets"].nunique() >= 2:
        t = f.groupby("num_facets")["time_per_sdp_s"].mean()
        out["scaling.facets_time_ratio"] = float(t.iloc[-1] / t.iloc[0])
        out["scaling.facets_time_ratio_max"] = float(t.max() / t.min())
        out["scaling.facets_success_rate"] = float(f["success"].mean())
        calls = f[f["success"]].groupby("num_facets")["num_sdp"].median()
        if calls.size:
            out["scaling.facets_sdp_calls_ratio"] = float(calls.max() / calls.min())
        out["scaling.facets_psd_sizes_constant"] = bool(f["max_psd_size"].nunique() == 1
                                                        and f["num_psd"].nunique() == 1)
        ok = f[f["success"]]
        if ok["num_facets"].nunique() >= 2:
            out.update(_ci("scaling.facets_total_time_rel_trend",
                           relative_trend(ok["num_facets"], ok["sdp_time_total_s"])))
            if "wall_time_s" in ok:
                out.update(_ci("scaling.facets_wall_time_rel_trend",
                               relative_trend(ok["num_facets"], ok["wall_time_s"])))
    return out


def _ci(key: str, trend: object) -> dict:
    return {key: float(trend.value), f"{key}_ci_low": float(trend.ci_low),
            f"{key}_ci_high": float(trend.ci_high)}


def _contacts_trends(c: pd.DataFrame) -> dict:
    """Fig. 5-9 / 5-10 as slopes with 95 % intervals over every successful random start
    (:mod:`experiments.trends`): SDP calls (relative trend), time per SDP and total time
    (``sdp_time_total_s``, the SDPs' wall time; log-log slopes); the number of PSD blocks
    against a least-squares line."""
    out: dict = {}
    n_psd = c.groupby("num_contacts")["num_psd"].max()
    a, b = np.polyfit(n_psd.index.to_numpy(float), n_psd.to_numpy(float), 1)
    out["scaling.contacts_num_psd_linear_resid"] = int(np.max(np.abs(np.rint(
        n_psd.to_numpy(float) - (a * n_psd.index.to_numpy(float) + b)))))
    out["scaling.contacts_num_psd_per_contact"] = float(a)
    ok = c[c["success"]]
    if ok["num_contacts"].nunique() >= 2:
        n = ok["num_contacts"]
        out.update(_ci("scaling.contacts_sdp_calls_rel_trend", relative_trend(n, ok["num_sdp"])))
        out.update(_ci("scaling.contacts_time_per_sdp_loglog_slope",
                       loglog_slope(n, ok["time_per_sdp_s"])))
        out.update(_ci("scaling.contacts_total_time_loglog_slope",
                       loglog_slope(n, ok["sdp_time_total_s"])))
        if "wall_time_s" in ok:
            out.update(_ci("scaling.contacts_wall_time_loglog_slope",
                           loglog_slope(n, ok["wall_time_s"])))
        out["scaling.contacts_time_per_sdp_slope_s"] = float(
            fit_trend(n, ok["time_per_sdp_s"]).value)
    return out
