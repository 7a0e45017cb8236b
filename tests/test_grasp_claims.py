"""Issue 22: the grasp claims judged on the thesis's own algorithms.

* Algorithm 2's thesis rows read the levels the BMI accepted before this workspace's facet
  move (:func:`experiments.grasp.facet_metrics`): a crossing made only by the facet move keeps
  the thesis row "no" while its "ours" twin is "confirmed".
* The thesis's step 2 of Algorithm 1 as written (eps fixed, any feasible grasp) cold-started
  (:data:`experiments.grasp.THESIS_STEP2`) is not its warm-started form, which returns the
  incumbent.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cwslib.contacts import Contact
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.examples import SPHERE_Q_W, diamond_polyhedron
from cwslib.grasp.records import IterationRecord, OptimizationResult
from experiments.claims import load_claims, verdict
from experiments.grasp import (
    THESIS_STEP2,
    binary_search_metrics,
    bmi_only_history,
    diamond_alternation_metrics,
    facet_metrics,
    geometries,
    soc_exact_metrics,
    sphere_fc_start,
)
from experiments.grasp_seeds_metrics import seeds_metrics

REFERENCE = Path(__file__).resolve().parents[1] / "conf" / "reference" / "thesis.yaml"


def _on_facets(diamond: object, facets: list[int]) -> list[Contact]:
    """One contact per facet index, at the foot of the perpendicular from the centre."""
    out = []
    for k in facets:
        n, b = diamond.facet_normals[k], diamond.facet_offsets[k]
        p = n * b / (n @ n)
        out.append(Contact(p, -n / np.linalg.norm(n), 1.0, 4))
    return out


def _record(it: int, contacts: list[Contact], eps: float, status: str) -> IterationRecord:
    return IterationRecord(iteration=it, contacts=contacts, eps_sos=eps, eps_exact=eps,
                           eps_exact_upper=eps, accepted=True, trial_eps=eps, bmi_status=status)


def _facet_move_run() -> tuple[object, OptimizationResult]:
    """Start on facets 0-3; a converged level; a facet move (contact 3 to facet 5); a
    converged level after it."""
    d = diamond_polyhedron()
    start, moved = _on_facets(d, [0, 1, 2, 3]), _on_facets(d, [0, 1, 2, 5])
    res = OptimizationResult(method="binary_search", variant="joint")
    res.history = [_record(0, start, 0.01, ""), _record(1, start, 0.02, "converged"),
                   _record(2, moved, 0.05, "facet_move"), _record(3, moved, 0.06, "converged")]
    return d, res


def test_facet_move_only_crossing_does_not_make_the_thesis_row_yes() -> None:
    d, res = _facet_move_run()
    assert [h.iteration for h in bmi_only_history(res)] == [0, 1]
    metrics = {**binary_search_metrics(d, res)}
    assert metrics["polyhedron.facets_changed"] == 1           # the whole run, facet move in
    assert metrics["polyhedron.facets_changed_by_bmi"] == 0     # Algorithm 2 alone
    assert metrics["polyhedron.eps_ratio_by_bmi"] == 2.0        # not 6
    rows = {r["id"]: r for r in load_claims(REFERENCE)}
    # the rows read the median over the per-seed runs: here every run is this one
    df = pd.DataFrame([{"case": "polyhedron", "seed": s, "metric": k, "value": v}
                       for s in range(5) for k, v in metrics.items()
                       if isinstance(v, (int, float))])
    metrics = seeds_metrics(df)
    assert verdict(rows["grasp.polyhedron_facets_change"], metrics)[0] == "no"
    assert verdict(rows["grasp.ours_polyhedron_facets_change"], metrics)[0] == "confirmed"
    assert verdict(rows["grasp.polyhedron_eps_grows"], metrics)[0] == "yes"


def test_no_facet_move_means_the_whole_run() -> None:
    d, res = _facet_move_run()
    for h in res.history:
        h.bmi_status = h.bmi_status and "converged"
    assert len(bmi_only_history(res)) == 4
    assert facet_metrics(d, res)["polyhedron.facets_changed_by_bmi"] == 1


def test_every_split_thesis_row_has_its_ours_twin() -> None:
    ids = {r["id"]: r for r in load_claims(REFERENCE)}
    split = ["grasp.sphere_contacts_spread_evenly", "grasp.sphere_eps_near_even_optimum",
             "grasp.polyhedron_facets_change", "grasp.polyhedron_contacts_more_even",
             "grasp.polyhedron_eps_grows", "grasp_reachability.unknown_layer_thin",
             "grasp_reachability.certificates_exist", "grasp_reachability.bmi_time"]
    for name in split:
        pipeline, row = name.split(".")
        twin = ids[f"{pipeline}.ours_{row}"]
        assert twin["kind"] in ("check", "timing") and ids[name]["metric"] != twin["metric"]
    for name in ("lyapunov.superposition_holds", "grasp.binary_search_larger_psd"):
        assert ids[name]["kind"] == "check"


def test_literal_step2_cold_started_differs_from_warm_started() -> None:
    """One iteration of Algorithm 1 on the sphere with the thesis's step 2: warm-started at the
    incumbent, the feasibility BMI returns the start (nothing to accept); cold-started it finds
    another feasible grasp."""
    sphere = geometries()["sphere"][0]
    start = sphere_fc_start(sphere, 1.0, 4)
    kw = {"max_iterations": 1, "l0_refreshes": 0, "min_trust_radius": 0.2}
    warm = bilinear_alternation(sphere, start, SPHERE_Q_W, step2="feasibility", **kw)
    cold = bilinear_alternation(sphere, start, SPHERE_Q_W, **THESIS_STEP2, **kw)

    def moved(res: OptimizationResult) -> float:
        return max(float(np.linalg.norm(a.position - b.position))
                   for a, b in zip(start, res.history[-1].contacts, strict=True))

    assert moved(warm) < 1e-9 and not warm.history[-1].accepted
    assert moved(cold) > 1e-4 and cold.history[-1].accepted
    assert cold.history[-1].eps_exact >= cold.history[0].eps_exact


def test_diamond_comparison_reads_algorithm_2_without_the_facet_move() -> None:
    """``polyhedron.binary_over_alternation``: Algorithm 2's last level before the facet move
    (eps 0.02, not the 0.06 after it) over the alternation's final eps."""
    d, binary = _facet_move_run()
    start = binary.history[0].contacts
    alt = OptimizationResult(method="alternation", variant="thesis")
    alt.history = [_record(0, start, 0.01, ""), _record(1, start, 0.016, "converged")]
    alt.history.append(IterationRecord(iteration=2, contacts=start, eps_sos=0.5, eps_exact=0.5,
                                       eps_exact_upper=0.5, accepted=False))
    m = diamond_alternation_metrics(alt, binary)
    assert m["polyhedron_alternation.eps_final"] == 0.016  # a rejected iteration is not final
    assert abs(m["polyhedron.binary_over_alternation"] - 0.02 / 0.016) < 1e-12
    rows = {r["id"]: r for r in load_claims(REFERENCE)}
    assert verdict(rows["grasp.binary_search_fewer_local_minima"], m)[0] == "yes"
    alt.history[1].eps_exact = 0.02
    m = diamond_alternation_metrics(alt, binary)
    assert verdict(rows["grasp.binary_search_fewer_local_minima"], m)[0] == "no"


def test_soc_exact_metrics_closed_form() -> None:
    rows = [{"iteration": 0, "sos_eps": 0.9, "exact_eps": 0.95, "exact_eps_upper": 1.05,
             "exact_soc_eps": 1.0},
            {"iteration": 3, "sos_eps": 2.002, "exact_eps": 1.9, "exact_eps_upper": 2.1,
             "exact_soc_eps": 2.0}]
    m = soc_exact_metrics("sphere_soc", rows, 2.5)
    assert abs(m["sphere_soc.sos_excess_exact_rel_max"] - 0.001) < 1e-12
    assert abs(m["sphere_soc.sos_gap_exact_rel_max"] - 0.1) < 1e-12
    assert abs(m["sphere_soc.exact_outside_bracket_rel_max"] - (-0.05)) < 1e-12
    assert m["sphere_soc.eps_final_exact"] == 2.0 and m["sphere_soc.eps_even_optimum_exact"] == 2.5
    ids = {r["id"]: r for r in load_claims(REFERENCE)}
    assert verdict(ids["grasp.soc_sos_below_exact_support"], m)[0] == "no"
    assert verdict(ids["grasp.soc_exact_inside_bracket"], m)[0] == "confirmed"
