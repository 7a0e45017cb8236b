"""The chapter-3 pipeline end to end (quick profile): results contract, configs, failures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cwslib import Contact
from cwslib.checks import support_region_lp
from cwslib.contact_sets import CONTACT_COLUMNS, contacts_table_rows
from cwslib.polygon import polygon_signed_distance

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def quick_run(quick_pipeline) -> Path:
    return quick_pipeline("cws")


@pytest.mark.slow
def test_results_contract(quick_run: Path):
    metrics = json.loads((quick_run / "metrics.json").read_text())
    assert all(isinstance(v, int | float | str | bool) for k, v in metrics.items()
               if k != "run.overrides")
    assert metrics["fig3_4_max_vertex_error_m"] < 1e-6
    assert metrics["sos_gap_max_rel"] < 0.03
    assert metrics["oracle_max_abs_error"] < 1e-6
    assert metrics["frame_invariance_max_rel"] < 1e-6
    for fig in ("fig3_4_cws_slice_support_region.png", "fig3_5_cws_margin.png"):
        assert (quick_run / "figures" / fig).stat().st_size > 10_000
    assert not list(quick_run.parent.glob(".cws.staging-*"))


@pytest.mark.slow
def test_contact_table_rebuilds_the_sets(quick_run: Path):
    """Re-check the published table with an independent tool (LP support region)."""
    contacts = pd.read_csv(quick_run / "tables" / "contacts.csv")
    margins = pd.read_csv(quick_run / "tables" / "margins.csv")
    cols = "set,contact,px,py,pz,nx,ny,nz,tx,ty,tz,mu,num_edges,max_force".split(",")
    assert list(contacts.columns) == cols
    for _, row in margins.iterrows():
        rows = contacts[contacts["set"] == row["set"]]
        cs = [
            Contact(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                    r["mu"], int(r["num_edges"]),
                    None if pd.isna(r["max_force"]) else float(r["max_force"]),
                    r[["tx", "ty", "tz"]].to_numpy(float))
            for _, r in rows.iterrows()
        ]
        poly = support_region_lp(cs, row["mass"])
        com = np.array([row["com_x"], row["com_y"]])
        assert polygon_signed_distance(poly, com) == pytest.approx(row["support_margin"],
                                                                   abs=1e-6)


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("contacts.mu=-1", "contacts.mu"),
        ("contacts.num_edges=2", "contacts.num_edges"),
        ("mass=0", "mass"),
        ("Q_w=[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],"
         "[0,0,0,0,0,-1]]", "Q_w"),
        ("contacts.muu=1", "muu"),
        ("contacts.mu=abc", "contacts.mu"),
    ],
)
def test_malformed_config_fails_before_solving(run_pipeline, tmp_path: Path, override: str,
                                              key: str):
    out = tmp_path / "results" / "cws"
    proc = run_pipeline("cws", "profile=quick", f"out_dir={out}", override, cwd=tmp_path)
    assert proc.returncode != 0
    assert key in proc.stderr
    assert not out.exists()


@pytest.mark.slow
def test_failed_run_leaves_earlier_results_untouched(run_pipeline, quick_run: Path,
                                                     tmp_path: Path):
    before = {p: p.read_bytes() for p in quick_run.rglob("*") if p.is_file()}
    # a CoM far outside every support: the Fig. 3-5 wrench leaves the CWS
    proc = run_pipeline("cws", "profile=quick", f"out_dir={quick_run}",
                        "fig3_5.com=[3.0,0.0,1.0]", cwd=tmp_path)
    assert proc.returncode != 0
    assert "fig3_5" in proc.stderr and "outside the CWS" in proc.stderr
    after = {p: p.read_bytes() for p in quick_run.rglob("*") if p.is_file()}
    assert after == before
    assert not list(quick_run.parent.glob(".cws.staging-*"))
    status = json.loads((quick_run.parent / ".status" / "cws.json").read_text())
    assert status["status"] == "failed" and status["stage"] == "fig3_5"


@pytest.mark.slow
def test_compare_writes_summary(quick_run: Path, tmp_path: Path):
    from experiments.compare import main

    results = quick_run.parent
    with pytest.raises(SystemExit):  # a quick-profile result never makes a summary by default
        main(["--results", str(results), "--reference",
              str(ROOT / "conf/reference/thesis.yaml"), "--quiet"])
    main(["--results", str(results), "--reference", str(ROOT / "conf/reference/thesis.yaml"),
          "--quiet", "--allow-partial"])
    table = pd.read_csv(results / "summary.csv")
    cws_rows = table[table["id"].str.startswith("cws.") & (table["kind"] == "claim")]
    assert len(cws_rows) >= 5
    assert set(cws_rows["reproduced"]) <= {"yes", "no", "not run"}
    assert (cws_rows["reproduced"] == "yes").sum() >= 5
    checks = table[table["id"].str.startswith("cws.") & (table["kind"] == "check")]
    assert set(checks["reproduced"]) <= {"confirmed", "not confirmed", "not run"}
    md = (results / "summary.md").read_text()
    assert "| id |" in md and "Fig. 3-4" in md


def test_contacts_table_rows_rebuild_the_cones():
    """The one writer of every pipeline's per-contact table: key columns first, then
    CONTACT_COLUMNS, then the extra ones; the rows rebuild each contact exactly (tangent of
    edge 0 included), ``num_edges``/``max_force`` None for second-order / unbounded cones."""
    lin = Contact([0.1, -0.2, 0.3], [0.0, 0.6, 0.8], 0.7, 6, 150.0, [1.0, 0.0, 0.0])
    soc = Contact([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.5, None)
    rows = contacts_table_rows([lin, soc], knot=3, t=0.25, extra={"fz": [10.0, 20.0],
                                                                  "eps": 0.5})
    assert list(rows[0]) == ["knot", "t", *CONTACT_COLUMNS, "fz", "eps"]
    assert [r["contact"] for r in rows] == [0, 1]
    assert [r["fz"] for r in rows] == [10.0, 20.0] and {r["eps"] for r in rows} == {0.5}
    assert rows[1]["num_edges"] is None and rows[1]["max_force"] is None
    r = rows[0]
    rebuilt = Contact([r["px"], r["py"], r["pz"]], [r["nx"], r["ny"], r["nz"]], r["mu"],
                      r["num_edges"], r["max_force"], [r["tx"], r["ty"], r["tz"]])
    np.testing.assert_allclose(rebuilt.edges, lin.edges, atol=1e-12)
    assert rebuilt.max_force == 150.0
    with pytest.raises(ValueError, match="fz"):
        contacts_table_rows([lin, soc], extra={"fz": [1.0]})
