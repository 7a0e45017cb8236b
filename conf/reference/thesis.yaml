# Thesis claims and reference values, one entry per row of results/summary.md.
# Every row: the claim, where the thesis makes it (`source`), where its number comes from
# (`value_source`: thesis text / figure / the thesis code / none), the metric of this workspace
# (results/<pipeline>/metrics.json; `over`/`minus` name a second metric for a ratio/difference),
# the rule fixed before the run, and `kind`:
#   claim  - a thesis claim, counted in the headline (yes / no / not run)
#   check  - an independent check or setup check of this workspace, listed apart
#   timing - a solve time beside the thesis's (a benchmark, never a reproduction)
# check: le/ge ours vs threshold; rel |ours - thesis| <= tol |thesis|; abs |ours - thesis| <= tol;
#   ge_rel/le_rel ours vs factor * thesis; between lo <= ours <= hi.
# A metric that no pipeline computes yet makes its row "not run".
claims:
- id: cws.fig3_4_slice_is_support_region
  pipeline: cws
  metric: fig3_4_max_vertex_error_m
  claim: 'Flat ground, large friction: the CWS slice through the gravity wrench equals the support region
    after scaling and rotation'
  source: Sec. 3.3, Fig. 3-4
  value_source: 'none (an equality: 0 m)'
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: m
  kind: claim
- id: cws.margin_frame_invariant
  pipeline: cws
  metric: frame_invariance_max_rel
  claim: The CWS margin does not depend on the choice of coordinate frame (p_w moved with the frame)
  source: Sec. 3.4, Eq. (3.14)-(3.15)
  value_source: none (an identity)
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: cws.fig3_5_ball_touches_boundary
  pipeline: cws
  metric: fig3_5_circle_to_boundary_rel
  claim: 'The CWS margin is the radius of the largest Q_w-ellipsoid about the desired wrench inside the
    CWS: the ball of radius eps touches the CWS boundary'
  source: Sec. 3.4, Fig. 3-5
  value_source: 'none (a definition: distance 0)'
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: cws.sos_is_lower_bound
  pipeline: cws
  metric: sos_excess_max_rel
  claim: The SOS certificate (Eq. 5.19) proves the CWS margin is no less than eps (excess above the exact
    margin, relative, at solver tolerance)
  source: Sec. 5.1, Eq. (5.19)
  value_source: 'none (a theorem: excess <= 0)'
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: cws.sos_gap_small
  pipeline: cws
  metric: sos_gap_max_rel
  claim: With quadratic multipliers the SOS bound is close to the exact margin (largest gap relative to
    the margin). The thesis states no tightness for the CWS margin; its words 'the gap is small' are about
    grasps (Sec. 5.3.5)
  source: Sec. 5.3.5 (grasp wording, applied here)
  value_source: thesis code as re-run for the field notes (0.2-1.2 % below exact on sphere grasps); not
    in the thesis text
  thesis: 0.012
  check: le
  threshold: 0.03
  unit: relative
  kind: claim
- id: cws.soc_sos_below_fine_linearization
  pipeline: cws
  metric: sos_soc_above_upper_max
  claim: 'With second-order cones the SOS bound (Eq. 5.20) is a lower bound of the true margin: it stays
    below the upper (circumscribed) end of the exact bracket (the next check row tests it against the
    lower end)'
  source: Sec. 5.1, Eq. (5.20)
  value_source: none (a theorem)
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: N (margin units)
  kind: claim
- id: cws.soc_sos_below_lower_end
  pipeline: cws
  metric: sos_soc_above_lower_max
  claim: The second-order-cone SOS bound lies below the lower (inscribed) end of the exact bracket, so
    it is proven below the true margin, not only below the upper end (a bound above the lower end would
    be inconclusive, not wrong)
  source: this workspace (Eq. 5.20 checked against the bracket)
  value_source: none
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: N (margin units)
  kind: check
- id: cws.support_region_margin_oracle
  pipeline: cws
  metric: oracle_max_abs_error
  claim: 'The support region margin is the CWS margin on the slice of Eq. (5.45): double description agrees
    with an independent LP projection'
  source: Sec. 5.4.1, Eq. (5.43)-(5.45)
  value_source: none (an identity)
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: m
  kind: claim
- id: walking.flat_knots
  pipeline: walking
  metric: flat.cws_polytope.n_knots
  claim: 'Flat-ground walk size: 397 knots (the schedule is configured to match; a setup check)'
  source: Sec. 4.3.1
  value_source: thesis text
  thesis: 397
  check: abs
  tol: 0
  unit: knots
  kind: check
- id: walking.terrain_knots
  pipeline: walking
  metric: terrain.cws_polytope.n_knots
  claim: 'Terrain walk size: 272 knots (configured; the thesis run lasts >= 29 s, ours 27.2 s)'
  source: Sec. 4.3.2
  value_source: thesis text
  thesis: 272
  check: abs
  tol: 0
  unit: knots
  kind: check
- id: walking.flat_vars_per_knot
  pipeline: walking
  metric: flat.cws_polytope.n_vars
  claim: 'Flat walk: 7543 decision variables for 397 knots = 19 per knot. Ours 17 per knot: the thesis
    declares the CAM slack s in R^3 (Eq. 4.19), our planner a scalar s (Eq. 4.22); 15 state variables
    + eps + s gives 17 or 19'
  source: Sec. 4.3.1; Eq. (4.19) vs (4.22)
  value_source: thesis text (7543 / 397)
  thesis: 19
  check: abs
  tol: 0
  over: flat.cws_polytope.n_knots
  unit: vars/knot
  kind: claim
  note: explained difference (scalar vs vector CAM slack), inferred from the text, not checked against
    the thesis code
- id: walking.terrain_vars_per_knot
  pipeline: walking
  metric: terrain.cws_polytope.n_vars
  claim: 'Terrain walk: 5168 decision variables for 272 knots = 19 per knot (see the flat row)'
  source: Sec. 4.3.2
  value_source: thesis text (5168 / 272)
  thesis: 19
  check: abs
  tol: 0
  over: terrain.cws_polytope.n_knots
  unit: vars/knot
  kind: claim
- id: walking.flat_cws_close_to_zmp
  pipeline: walking
  metric: flat.cws_vs_zmp_rms_com_m
  claim: On flat ground the CWS planner's CoM path is very similar to the ZMP planner's (RMS distance,
    worse of the two CoM regions; a CoM with no sway at all scores 0.038 m, so the rule fails it)
  source: Sec. 4.3.1, Fig. 4-5, 4-7
  value_source: none
  thesis: null
  check: le
  threshold: 0.02
  unit: m
  kind: claim
- id: walking.flat_cws_margin_like_zmp
  pipeline: walking
  metric: flat.cws_polytope.margin_corr_zmp
  claim: 'Flat ground: the CWS plan''s margin per knot is very similar to the ZMP plan''s (correlation
    over knots)'
  source: Sec. 4.3.1, Fig. 4-6
  value_source: none
  thesis: null
  check: ge
  threshold: 0.9
  unit: correlation
  kind: claim
- id: walking.flat_zmp_feasible
  pipeline: walking
  metric: flat.zmp.min_margin
  claim: 'On flat ground the ZMP plan is feasible (non-negative CWS margin at every knot): the CWS generalizes
    the ZMP support region there'
  source: Sec. 4.3.1, Sec. 2.1.1
  value_source: none
  thesis: 0.0
  check: ge
  threshold: -1.0e-06
  unit: N
  kind: claim
- id: walking.flat_margin_spikes_in_double_support
  pipeline: walking
  metric: flat.cws_polytope.margin_double_over_single
  claim: Flat-ground CWS margin spikes in double support (median double / median single support)
  source: Sec. 4.3.1, Fig. 4-6
  value_source: none
  thesis: null
  check: ge
  threshold: 1.0
  unit: ratio
  kind: claim
- id: walking.flat_cam_human_magnitude
  pipeline: walking
  metric: flat.cws_polytope.max_normalized_cam
  claim: 'Flat ground: normalized CAM |k_G|/(M V H) of the same magnitude as (or smaller than) human walking;
    human < 0.02 (Popovic, Hofmann, Herr, ICRA 2004, same normalization as Herr & Popovic 2008); rule:
    at most 2x the human value (our metric is the Euclidean norm, >= every axis); ours: V = 0.198 m/s
    (CoM travel over the walking time, about 1/6 of the human speeds behind the normalization), max |k_G|
    per axis 0.90 / 0.98 / 0.83 kg m^2/s (x / y / z, polytope region). tables/cam_sweep.csv: over CoM
    box half sizes 0.05-0.3 m and CAM weights 3-300 the lowest value is 0.073 (0.2 m, 30); a 0.05 m box
    raises it to 0.6-1.7 and weight 300 pushes the margin to its 5 N floor. The field notes record no
    CoM box or CAM weight of the thesis code (only the margin weight 100), so which setting Fig. 4-8 used
    cannot be told'
  source: 'Sec. 4.3.1, Fig. 4-8 (human: Fig. 4-3, Herr & Popovic 2008)'
  value_source: Popovic et al. 2004 (< 0.02); the thesis gives no number
  thesis: 0.02
  check: le
  threshold: 0.04
  unit: M V H
  kind: claim
- id: walking.terrain_cam_same_scale
  pipeline: walking
  metric: terrain.cws_polytope.max_normalized_cam
  claim: 'Terrain: normalized CAM larger than human flat-ground walking but in the same scale; rule: within
    10x the human value 0.02; ours: V = 0.135 m/s, max |k_G| per axis 10.4 / 4.0 / 3.2 kg m^2/s (x / y
    / z, polytope region)'
  source: Sec. 4.3.2, Fig. 4-16
  value_source: Popovic et al. 2004 (< 0.02); the thesis gives no number
  thesis: 0.02
  check: between
  lo: 0.02
  hi: 0.2
  unit: M V H
  kind: claim
- id: walking.flat_cam_bound_tight_polytope
  pipeline: walking
  metric: flat.cws_polytope.cam_bound_over_actual
  claim: 'Minimizing the CAM upper bound keeps the actual CAM small: the bound s of Eq. (4.19) is tight
    enough to constrain |k_G|_1 (flat ground, polytope CoM region; median s over median |k_G|_1 over the
    knots; rule: at most 2); tables/cam_sweep.csv: 1.6-2.9 with a 0.05 m box, 6.8 with the configured
    0.3 m box (the region-size x velocity term of Eq. 4.19 dominates)'
  source: Sec. 4.2.4, Eq. (4.14)-(4.19), (4.36)
  value_source: none
  thesis: 1.0
  check: le
  threshold: 2.0
  unit: ratio
  kind: claim
- id: walking.flat_cam_bound_tight_ellipsoid
  pipeline: walking
  metric: flat.cws_ellipsoid.cam_bound_over_actual
  claim: The same with the ellipsoidal CoM region (the bound of Eq. 4.35)
  source: Sec. 4.2.4, Eq. (4.33)-(4.35)
  value_source: none
  thesis: 1.0
  check: le
  threshold: 2.0
  unit: ratio
  kind: claim
- id: walking.terrain_zmp_negative_margin
  pipeline: walking
  metric: terrain.zmp.negative_margin_knots
  claim: On the cinderblocks the ZMP plan has negative CWS margin at some knots
  source: Sec. 4.3.2, Fig. 4-10a
  value_source: none ('some')
  thesis: null
  check: ge
  threshold: 1
  unit: knots
  kind: claim
- id: walking.terrain_zmp_friction_violation
  pipeline: walking
  metric: terrain.zmp.max_friction_violation
  claim: The ZMP plan's contact forces leave the friction cones (minimal relaxation of the second-order
    cones; 1e-3 N is 3 orders above the solver tolerance)
  source: Sec. 4.3.2, Fig. 4-10b
  value_source: none
  thesis: null
  check: ge
  threshold: 0.001
  unit: N
  kind: claim
- id: walking.terrain_cws_polytope_margin_positive_eq49
  pipeline: walking
  metric: terrain_eq49.cws_polytope.min_margin
  claim: 'CWS plan (polytope CoM region), Eq. (4.9) as written (margin slack >= 0, planner.min_margin
    = 0): the margin stays positive at every knot. With the summed objective some single-support knots
    sit on the CWS boundary (~1e-9 N), so ''positive'' does not hold strictly'
  source: Sec. 4.3.2, Fig. 4-11, Eq. (4.9)
  value_source: none ('always positive')
  thesis: 0.0
  check: ge
  threshold: 1.0e-06
  unit: N
  kind: claim
- id: walking.terrain_cws_ellipsoid_margin_positive_eq49
  pipeline: walking
  metric: terrain_eq49.cws_ellipsoid.min_margin
  claim: Same with the ellipsoidal CoM region
  source: Sec. 4.3.2, Fig. 4-11, Eq. (4.9)
  value_source: none
  thesis: 0.0
  check: ge
  threshold: 1.0e-06
  unit: N
  kind: claim
- id: walking.terrain_cws_polytope_margin_floor
  pipeline: walking
  metric: terrain.cws_polytope.min_margin
  claim: The independent evaluator (double description, Eq. 4.8) confirms the planner's margin floor planner.min_margin
    = 5 N at every knot (polytope region)
  source: this workspace (Eq. 4.8 re-evaluated)
  value_source: none
  thesis: 5.0
  check: ge
  threshold: 4.999999
  unit: N
  kind: check
- id: walking.terrain_cws_polytope_friction_ok
  pipeline: walking
  metric: terrain.cws_polytope.max_friction_violation
  claim: 'CWS plan (polytope region): contact forces inside the true friction cones (implied by Eq. 4.4
    with inscribed cones; an evaluator consistency check)'
  source: Sec. 4.3.2, Fig. 4-12a
  value_source: none
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: N
  kind: check
- id: walking.terrain_cws_ellipsoid_friction_ok
  pipeline: walking
  metric: terrain.cws_ellipsoid.max_friction_violation
  claim: 'CWS plan (ellipsoidal region): contact forces inside the friction cones (implied by Eq. 4.4;
    a consistency check)'
  source: Sec. 4.3.2, Fig. 4-12b
  value_source: none
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: N
  kind: check
- id: walking.terrain_cws_polytope_less_sway
  pipeline: walking
  metric: terrain.cws_polytope.com_y_std_over_zmp
  claim: The CWS CoM path (polytope region) sways less in y than the ZMP path (std of CoM y, ratio)
  source: Sec. 4.3.2, Fig. 4-14a
  value_source: none
  thesis: null
  check: le
  threshold: 1.0
  unit: ratio
  kind: claim
- id: walking.terrain_cws_ellipsoid_less_sway
  pipeline: walking
  metric: terrain.cws_ellipsoid.com_y_std_over_zmp
  claim: The CWS CoM path (ellipsoidal region) sways less in y than the ZMP path (std of CoM y, ratio)
  source: Sec. 4.3.2, Fig. 4-14b
  value_source: none
  thesis: null
  check: le
  threshold: 1.0
  unit: ratio
  kind: claim
- id: walking.flat_polytope_time
  pipeline: walking
  metric: flat.cws_polytope.solve_time_s
  claim: 'Flat walk, polytope CoM region: solve time (thesis: Intel i7, solver not named; ours: 2 cores
    + Clarabel)'
  source: Sec. 4.3.1
  value_source: thesis text
  thesis: 9.0
  check: le
  threshold: 9.0
  unit: s
  kind: timing
- id: walking.flat_ellipsoid_time
  pipeline: walking
  metric: flat.cws_ellipsoid.solve_time_s
  claim: 'Flat walk, ellipsoid CoM region: solve time (thesis: Intel i7, solver not named; ours: 2 cores
    + Clarabel)'
  source: Sec. 4.3.1
  value_source: thesis text
  thesis: 6.2
  check: le
  threshold: 6.2
  unit: s
  kind: timing
- id: walking.terrain_polytope_time
  pipeline: walking
  metric: terrain.cws_polytope.solve_time_s
  claim: 'Terrain walk, polytope CoM region: solve time (thesis: Intel i7, solver not named; ours: 2 cores
    + Clarabel)'
  source: Sec. 4.3.2
  value_source: thesis text
  thesis: 9.0
  check: le
  threshold: 9.0
  unit: s
  kind: timing
- id: walking.terrain_ellipsoid_time
  pipeline: walking
  metric: terrain.cws_ellipsoid.solve_time_s
  claim: 'Terrain walk, ellipsoid CoM region: solve time (thesis: Intel i7, solver not named; ours: 2
    cores + Clarabel)'
  source: Sec. 4.3.2
  value_source: thesis text
  thesis: 5.6
  check: le
  threshold: 5.6
  unit: s
  kind: timing
- id: grasp.force_closure_all_geometries
  pipeline: grasp
  metric: seeds.force_closure.found_count.median
  claim: 'Force-closure contacts are found on the sphere, ellipsoid, polyhedron (facets not prescribed)
    and cylinder with both cone models (8 cases). Judged on the median of 5 runs, so the rule holds in
    at least 3 of 5 (seed 0 the pipeline''s randomizations of Algorithm 4, seeds 1-4 others; runs: grasp
    tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-8
  value_source: thesis figure (4 geometries x 2 cone models)
  thesis: 8
  check: ge
  threshold: 8
  unit: grasps
  kind: claim
- id: grasp.sphere_contacts_spread_evenly
  pipeline: grasp
  metric: seeds.sphere_lin_thesis.contact_angle_spread_deg.median
  claim: 'Bilinear alternation spreads the 3 sphere contacts evenly, the known best 3-point grasp (largest
    deviation of a pairwise angle from 120 deg; the thesis''s step 2 as written: eps fixed at eps_k, any
    feasible grasp, Algorithm 4 cold-started (case sphere_lin_thesis)). Judged on the median of 5 runs,
    so the rule holds in at least 3 of 5 (seed 0 the pipeline''s start, seeds 1-4 each contact moved by
    5 % of the object''s size; range: seeds.*.min/max, runs: grasp tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-15
  value_source: none (120 deg is the known optimum the thesis cites)
  thesis: 0
  check: le
  threshold: 5
  unit: deg
  kind: claim
- id: grasp.sphere_eps_near_even_optimum
  pipeline: grasp
  metric: seeds.sphere_lin_thesis.eps_final.median
  claim: 'Bilinear alternation reaches the best 3-contact sphere grasp: final exact eps over the exact
    eps of the evenly spaced great-circle grasp (same Q_w), from a non-degenerate force-closure start
    (the thesis''s step 2 as written: eps fixed at eps_k, any feasible grasp, Algorithm 4 cold-started
    (case sphere_lin_thesis)). Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed
    0 the pipeline''s start, seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max,
    runs: grasp tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-15/5-16
  value_source: none (the optimum is computed independently)
  thesis: 1.0
  check: ge
  threshold: 0.98
  over: sphere_lin.eps_even_optimum
  unit: ratio
  kind: claim
- id: grasp.ours_sphere_contacts_spread_evenly
  pipeline: grasp
  metric: seeds.sphere_lin.contact_angle_spread_deg.median
  claim: 'Ours (this workspace''s step 2: eps >= eps_k maximized with an objective weight, warm-started
    at the incumbent, l0 refreshed (case sphere_lin)): the 3 sphere contacts end evenly spread (within
    5 deg). Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s
    start, seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp
    tables/seeds.csv)'
  source: this workspace (Algorithm 1, step 2 modified)
  value_source: none (120 deg is the known optimum the thesis cites)
  thesis: 0
  check: le
  threshold: 5
  unit: deg
  kind: check
- id: grasp.ours_sphere_eps_near_even_optimum
  pipeline: grasp
  metric: seeds.sphere_lin.eps_final.median
  claim: 'Ours (this workspace''s step 2: eps >= eps_k maximized with an objective weight, warm-started
    at the incumbent, l0 refreshed (case sphere_lin)): final exact eps over the evenly spaced grasp''s
    (>= 0.98). Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s
    start, seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp
    tables/seeds.csv)'
  source: this workspace (Algorithm 1, step 2 modified)
  value_source: none (the optimum is computed independently)
  thesis: 1.0
  check: ge
  threshold: 0.98
  over: sphere_lin.eps_even_optimum
  unit: ratio
  kind: check
- id: grasp.alternation_eps_monotone
  pipeline: grasp
  metric: sphere_lin.eps_monotone
  claim: 'Algorithm 1''s eps never decreases (footnote of Sec. 5.3.4: step 2''s solution is feasible for
    step 1). Here true by construction: an iteration is accepted only if the SOS bound and the exact eps
    do not decrease (1 = holds)'
  source: Sec. 5.3.4 (footnote to Algorithm 1)
  value_source: none (a theorem)
  thesis: 1
  check: ge
  threshold: 1
  unit: bool
  kind: check
- id: grasp.sos_below_exact
  pipeline: grasp
  metric: sphere_lin.sos_excess_rel_max
  claim: The SOS certificate (Eq. 5.41) is a lower bound of the exact epsilon (excess above it, relative,
    at solver tolerance)
  source: Sec. 5.3.5, Fig. 5-16
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: grasp.sos_gap_small
  pipeline: grasp
  metric: sphere_lin.sos_gap_rel_max
  claim: The gap between the SOS lower bound and the exact epsilon is small (largest relative gap over
    the iterations)
  source: Sec. 5.3.5, Fig. 5-16
  value_source: thesis code as re-run for the field notes (0.2-1.2 %); the thesis says 'small'
  thesis: 0.012
  check: le
  threshold: 0.03
  unit: relative
  kind: claim
- id: grasp.soc_sos_below_exact
  pipeline: grasp
  metric: sphere_soc.sos_excess_rel_max
  claim: 'Second-order cones: the SOS bound (Eq. 5.42) stays below the exact epsilon (upper end of its
    bracket; the lower end in the check row)'
  source: Sec. 5.3.5, Fig. 5-17
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: grasp.soc_sos_below_lower_end
  pipeline: grasp
  metric: sphere_soc.sos_above_lower_rel_max
  claim: 'Second-order cones: the SOS bound lies below the lower end of the exact epsilon bracket, so
    it is proven below the true epsilon (above it would be inconclusive, not wrong)'
  source: this workspace (Eq. 5.42 checked against the bracket)
  value_source: none
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: check
- id: grasp.soc_sos_gap_small
  pipeline: grasp
  metric: sphere_soc.sos_gap_rel_max
  claim: 'The SOS gap is small also where the bound is not exact: second-order cones, where l0 = 1 is
    known to be loose (largest relative gap to the bracket''s upper end)'
  source: Sec. 5.3.5, Fig. 5-17
  value_source: thesis code as re-run for the field notes (0.2-1.2 %); the thesis says 'small'
  thesis: 0.012
  check: le
  threshold: 0.03
  unit: relative
  kind: claim
- id: grasp.soc_eps_near_even_optimum
  pipeline: grasp
  metric: sphere_soc.eps_final
  claim: 'Second-order cones: the alternation reaches the best 3-contact sphere grasp (final over the
    evenly spaced great-circle grasp''s exact eps, lower end of the bracket)'
  source: Sec. 5.3.5, Fig. 5-17
  value_source: none
  thesis: 1.0
  check: ge
  threshold: 0.98
  over: sphere_soc.eps_even_optimum
  unit: ratio
  kind: claim
- id: grasp.polyhedron_facets_change
  pipeline: grasp
  metric: seeds.polyhedron.facets_changed_by_bmi.median
  claim: 'Binary search on the diamond moves contacts to other facets (contacts whose facet changed; Algorithm
    2 as the thesis runs it: the levels the BMI accepted before this workspace''s first facet move). Judged
    on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s start, seeds
    1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-18/5-19
  value_source: none ('the facets ... are changed')
  thesis: 1
  check: ge
  threshold: 1
  unit: contacts
  kind: claim
  note: 'the committed run''s only crossing (iteration 10) is the facet-move step added here; the warm-started
    BMI alone never leaves the current facets (0 crossings with binary_search_facet_candidates=0): see
    the ours_ row (single-run note, before the per-seed runs)'
- id: grasp.polyhedron_contacts_more_even
  pipeline: grasp
  metric: seeds.polyhedron.contact_resultant_by_bmi.median
  claim: 'Diamond: optimized contacts are more evenly distributed than the initial ones (length of the
    mean unit vector from the centre to the contacts, final over initial; Algorithm 2 as the thesis runs
    it: the levels the BMI accepted before this workspace''s first facet move). Judged on the median of
    5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s start, seeds 1-4 each contact
    moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-19
  value_source: none
  thesis: null
  check: le
  threshold: 1.0
  unit: ratio
  kind: claim
- id: grasp.polyhedron_eps_grows
  pipeline: grasp
  metric: seeds.polyhedron.eps_ratio_by_bmi.median
  claim: 'Binary search on the diamond improves the grasp (final over initial exact eps; Algorithm 2 as
    the thesis runs it: the levels the BMI accepted before this workspace''s first facet move). Judged
    on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s start, seeds
    1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp tables/seeds.csv)'
  source: Sec. 5.3.5, Fig. 5-20
  value_source: none
  thesis: null
  check: ge
  threshold: 1.05
  unit: ratio
  kind: claim
- id: grasp.ours_polyhedron_facets_change
  pipeline: grasp
  metric: seeds.polyhedron.facets_changed.median
  claim: 'Ours (Algorithm 2 with this workspace''s facet move (single-contact moves to adjacent facets,
    ranked by qhull, certified by SOS, when a level''s BMI fails)): contacts whose facet changed over
    the whole run. Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s
    start, seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp
    tables/seeds.csv)'
  source: this workspace (facet move added to Algorithm 2)
  value_source: none
  thesis: 1
  check: ge
  threshold: 1
  unit: contacts
  kind: check
- id: grasp.ours_polyhedron_contacts_more_even
  pipeline: grasp
  metric: seeds.polyhedron.contact_resultant_final_over_initial.median
  claim: 'Ours (Algorithm 2 with this workspace''s facet move (single-contact moves to adjacent facets,
    ranked by qhull, certified by SOS, when a level''s BMI fails)): contacts more evenly spread at the
    end (resultant ratio <= 1). Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed
    0 the pipeline''s start, seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max,
    runs: grasp tables/seeds.csv)'
  source: this workspace (facet move added to Algorithm 2)
  value_source: none
  thesis: null
  check: le
  threshold: 1.0
  unit: ratio
  kind: check
- id: grasp.ours_polyhedron_eps_grows
  pipeline: grasp
  metric: seeds.polyhedron.eps_ratio.median
  claim: 'Ours (Algorithm 2 with this workspace''s facet move (single-contact moves to adjacent facets,
    ranked by qhull, certified by SOS, when a level''s BMI fails)): final over initial exact eps (>= 1.05).
    Judged on the median of 5 runs, so the rule holds in at least 3 of 5 (seed 0 the pipeline''s start,
    seeds 1-4 each contact moved by 5 % of the object''s size; range: seeds.*.min/max, runs: grasp tables/seeds.csv)'
  source: this workspace (facet move added to Algorithm 2)
  value_source: none
  thesis: null
  check: ge
  threshold: 1.05
  unit: ratio
  kind: check
- id: grasp.binary_search_larger_psd
  pipeline: grasp
  metric: polyhedron.max_psd_joint_over_alternation
  claim: 'Binary search (Algorithm 2) deals with larger PSD constraints than the bilinear alternation
    (products of multipliers with contact variables) (a property of the formulation, true by construction:
    the joint BMI''s lifted blocks hold the multiplier-contact products)'
  source: Sec. 5.3.4
  value_source: none
  thesis: null
  check: ge
  threshold: 1.0001
  unit: ratio
  kind: check
- id: grasp.scaling_max_psd_constant_in_contacts
  pipeline: grasp
  metric: scaling.contacts_max_psd_size
  claim: The largest PSD constraint keeps its size as the number of contacts grows (largest minus smallest
    over the sweep)
  source: Sec. 5.3.5
  value_source: none
  thesis: 0
  check: le
  threshold: 0
  minus: scaling.contacts_max_psd_size_min
  unit: rows
  kind: claim
- id: grasp.scaling_num_psd_linear_in_contacts
  pipeline: grasp
  metric: scaling.contacts_num_psd_linear_resid
  claim: The number of PSD constraints increases linearly with the number of contacts (largest residual
    of an exact line fit)
  source: Sec. 5.3.5
  value_source: none
  thesis: 0
  check: le
  threshold: 0
  unit: blocks
  kind: claim
- id: grasp.scaling_calls_flat_in_contacts
  pipeline: grasp
  metric: scaling.contacts_sdp_calls_rel_trend_ci_low
  claim: 'The number of SDP calls stays almost constant with the number of contacts: the 95 % CI of the
    relative trend (slope x range / mean, over all random starts) lies inside [-0.25, 0.25]'
  source: Sec. 5.3.5, Fig. 5-9
  value_source: none ('almost constant')
  thesis: 0.0
  check: interval_within
  metric_high: scaling.contacts_sdp_calls_rel_trend_ci_high
  lo: -0.25
  hi: 0.25
  unit: relative
  kind: claim
- id: grasp.scaling_time_linear_in_contacts
  pipeline: grasp
  metric: scaling.contacts_time_per_sdp_loglog_slope_ci_low
  claim: 'Time per SDP scales linearly with the number of contacts: the 95 % CI of the log-log slope lies
    inside [0.5, 1.5]'
  source: Sec. 5.3.5, Fig. 5-10
  value_source: 'none (''linearly'': exponent 1)'
  thesis: 1.0
  check: interval_within
  metric_high: scaling.contacts_time_per_sdp_loglog_slope_ci_high
  lo: 0.5
  hi: 1.5
  unit: exponent
  kind: claim
- id: grasp.scaling_total_time_linear_in_contacts
  pipeline: grasp
  metric: scaling.contacts_total_time_loglog_slope_ci_low
  claim: 'The total computation time scales linearly with the number of contacts: the 95 % CI of the log-log
    slope lies inside [0.5, 1.5]'
  source: Sec. 5.3.5
  value_source: none
  thesis: 1.0
  check: interval_within
  metric_high: scaling.contacts_total_time_loglog_slope_ci_high
  lo: 0.5
  hi: 1.5
  unit: exponent
  kind: claim
- id: grasp.scaling_psd_unchanged_by_facets
  pipeline: grasp
  metric: scaling.facets_psd_sizes_constant
  claim: The number of polyhedron facets affects neither the size nor the number of the PSD constraints
    (1 = holds)
  source: Sec. 5.3.5, Fig. 5-11
  value_source: none
  thesis: 1
  check: ge
  threshold: 1
  unit: bool
  kind: claim
- id: grasp.scaling_total_time_flat_in_facets
  pipeline: grasp
  metric: scaling.facets_total_time_rel_trend_ci_low
  claim: 'The total computation time stays almost constant with the number of facets (10 to 100 facets,
    4 contacts): the 95 % CI of the relative trend lies inside [-0.25, 0.25]'
  source: Sec. 5.3.5, Fig. 5-11
  value_source: none ('almost constant')
  thesis: 0.0
  check: interval_within
  metric_high: scaling.facets_total_time_rel_trend_ci_high
  lo: -0.25
  hi: 0.25
  unit: relative
  kind: claim
- id: grasp.sphere_alternation_time
  pipeline: grasp
  metric: sphere_lin.wall_time_s
  claim: 'Sphere bilinear alternation: wall time (thesis: MOSEK on an Intel i7)'
  source: Sec. 5.3.5
  value_source: thesis text
  thesis: 172
  check: le
  threshold: 172
  unit: s
  kind: timing
- id: grasp.polyhedron_binary_search_time
  pipeline: grasp
  metric: polyhedron.wall_time_s
  claim: 'Diamond binary search: wall time (thesis: about an hour with MOSEK)'
  source: Sec. 5.3.5
  value_source: thesis text ('around an hour')
  thesis: 3600
  check: le
  threshold: 3600
  unit: s
  kind: timing
- id: grasp.soc_sos_below_exact_support
  pipeline: grasp
  metric: sphere_soc.sos_excess_exact_rel_max
  claim: 'Second-order cones: the SOS bound (Eq. 5.42) stays below the exact epsilon of Eq. 5.38 (no
    bracket: the minimum over directions of the exact support function of the disc wrench set, SLSQP
    from the inscribed 16-gon hull''s best facet normals; largest relative excess over the accepted iterations)'
  source: Sec. 5.3.5, Fig. 5-17
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: grasp.soc_exact_inside_bracket
  pipeline: grasp
  metric: sphere_soc.exact_outside_bracket_rel_max
  claim: 'The exact second-order-cone epsilon (support function) lies inside the inscribed/circumscribed
    32-gon bracket at every accepted iteration (largest relative distance outside it; <= 0 inside)'
  source: this workspace (Eq. 5.38 computed two ways)
  value_source: none
  thesis: 0
  check: le
  threshold: 1.0e-09
  unit: relative
  kind: check
- id: grasp.soc_exact_near_even_optimum
  pipeline: grasp
  metric: sphere_soc.eps_final_exact
  claim: 'Second-order cones: final exact epsilon (support function) over the exact epsilon of the evenly
    spaced great-circle grasp (the claim row above with exact values instead of bracket lower ends)'
  source: Sec. 5.3.5, Fig. 5-17
  value_source: none
  thesis: 1.0
  check: ge
  threshold: 0.98
  over: sphere_soc.eps_even_optimum_exact
  unit: ratio
  kind: check
- id: grasp.binary_search_fewer_local_minima
  pipeline: grasp
  metric: polyhedron.binary_over_alternation
  claim: 'Binary search (Algorithm 2) is less prone to local minima than the bilinear alternation (Algorithm
    1): from the same diamond start, final exact eps of Algorithm 2 (without this workspace''s facet move)
    over that of Algorithm 1 with the thesis''s step 2 as written (case polyhedron_alternation), >= 1.05'
  source: Sec. 5.3.4
  value_source: none
  thesis: null
  check: ge
  threshold: 1.05
  unit: ratio
  kind: claim
  note: 'lands at the next grasp rerun. Both runs end by a budget: Algorithm 2 by its 12 levels (all
    accepted in the committed run), Algorithm 1 by its 10 iterations or 400 s; a 2-iteration trial of
    Algorithm 1 reached 0.0528 against Algorithm 2''s 0.0423'
- id: grasp_reachability.most_within_5_sdp
  pipeline: grasp_reachability
  metric: thesis_formulation.within5_frac
  claim: When the sequential SDP solves the IK, in most cases it converges within 5 SDP calls (share of
    reachable targets; the thesis formulation (the thesis code's IK BMI without this workspace's ik.axis_cuts),
    300 targets; 'within 5' read as at most 5 calls, the strict reading in the check row below)
  source: Sec. 5.3.5 (Kinematics), Fig. 5-13
  value_source: thesis text (81.36 %)
  thesis: 0.8136
  check: ge
  threshold: 0.5
  unit: fraction
  kind: claim
- id: grasp_reachability.within_5_sdp_value
  pipeline: grasp_reachability
  metric: thesis_formulation.within5_frac
  claim: Share of reachable targets solved within 5 SDP calls (at most 5) vs the thesis's 81.36 % (the
    thesis formulation (the thesis code's IK BMI without this workspace's ik.axis_cuts), 300 targets;
    UR5 for the IRB140; box placement unknown)
  source: Sec. 5.3.5, Fig. 5-13
  value_source: thesis text
  thesis: 0.8136
  check: abs
  tol: 0.1
  unit: fraction
  kind: claim
- id: grasp_reachability.within_5_sdp_strict
  pipeline: grasp_reachability
  metric: thesis_formulation.within5_strict_frac
  claim: 'The other reading of ''within 5 SDP calls'': fewer than 5 (thesis formulation, 300 targets;
    40 % in the committed table, the metric lands at the next rerun)'
  source: Sec. 5.3.5, Fig. 5-13
  value_source: thesis text
  thesis: 0.8136
  check: abs
  tol: 0.1
  unit: fraction
  kind: check
- id: grasp_reachability.ours_within_5_sdp
  pipeline: grasp_reachability
  metric: within5_frac
  claim: 'Ours (ik.axis_cuts, 10,000 targets): share of reachable targets solved in at most 5 SDP calls
    vs the thesis''s 81.36 % (fewer than 5: 52 % in the committed table; the ours_within_5_sdp_strict
    row at the next rerun)'
  source: this workspace (axis cuts added to Eq. 5.23-5.26)
  value_source: thesis text
  thesis: 0.8136
  check: abs
  tol: 0.1
  unit: fraction
  kind: check
- id: grasp_reachability.ours_within_5_sdp_strict
  pipeline: grasp_reachability
  metric: within5_strict_frac
  claim: 'Ours (ik.axis_cuts): the same, fewer than 5 SDP calls'
  source: this workspace (axis cuts added to Eq. 5.23-5.26)
  value_source: thesis text
  thesis: 0.8136
  check: abs
  tol: 0.1
  unit: fraction
  kind: check
- id: grasp_reachability.unknown_layer_thin
  pipeline: grasp_reachability
  metric: thesis_formulation.unknown_frac
  claim: 'The unknown (blue) layer is thin: the sequential SDP either proves reachability or certifies
    infeasibility for most targets (the thesis formulation (the thesis code''s IK BMI without this workspace''s
    ik.axis_cuts), 300 targets; rule: <= 10 % of the box)'
  source: Sec. 5.3.5, Fig. 5-12
  value_source: none
  thesis: null
  check: le
  threshold: 0.1
  unit: fraction
  kind: claim
- id: grasp_reachability.ours_unknown_layer_thin
  pipeline: grasp_reachability
  metric: unknown_frac
  claim: 'Ours (ik.axis_cuts, 10,000 targets): the unknown layer is thin (<= 10 % of the box)'
  source: this workspace (axis cuts added to Eq. 5.23-5.26)
  value_source: none
  thesis: null
  check: le
  threshold: 0.1
  unit: fraction
  kind: check
- id: grasp_reachability.certificates_exist
  pipeline: grasp_reachability
  metric: thesis_formulation.unreachable_frac
  claim: The relaxation certifies global infeasibility for some targets (the thesis formulation (the thesis
    code's IK BMI without this workspace's ik.axis_cuts), 300 targets)
  source: Sec. 5.3.5, Fig. 5-12
  value_source: none
  thesis: null
  check: ge
  threshold: 0.0001
  unit: fraction
  kind: claim
- id: grasp_reachability.ours_certificates_exist
  pipeline: grasp_reachability
  metric: unreachable_frac
  claim: 'Ours (ik.axis_cuts, 10,000 targets): the relaxation certifies some targets'
  source: this workspace (axis cuts added to Eq. 5.23-5.26)
  value_source: none
  thesis: null
  check: ge
  threshold: 0.0001
  unit: fraction
  kind: check
- id: grasp_reachability.certificates_sound
  pipeline: grasp_reachability
  metric: unreachable_ipopt_reached
  claim: No target certified unreachable is reached by multi-start nonlinear IK (certificates of the formulation
    with ik.axis_cuts, valid equalities of the same IK; the thesis formulation certifies none of its 300
    targets)
  source: Sec. 5.3.5, Fig. 5-12; App. A.3
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 0
  unit: targets
  kind: claim
- id: grasp_reachability.reachable_is_reached
  pipeline: grasp_reachability
  metric: fk_error_max_m
  claim: 'Converged BMIs (t = 0) are IK solutions: pinocchio FK of the recovered joint angles reaches
    the target'
  source: Sec. 5.3.5; App. A.3, Lemma 3
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.001
  unit: m
  kind: claim
- id: grasp_reachability.bmi_time
  pipeline: grasp_reachability
  metric: thesis_formulation.mean_bmi_time_s
  claim: 'Mean time per IK BMI (the thesis formulation (the thesis code''s IK BMI without this workspace''s
    ik.axis_cuts), 300 targets; thesis: MOSEK, Intel i7)'
  source: Sec. 5.3.5
  value_source: thesis text
  thesis: 0.25
  check: le
  threshold: 0.25
  unit: s
  kind: timing
- id: grasp_reachability.ours_bmi_time
  pipeline: grasp_reachability
  metric: mean_bmi_time_s
  claim: 'Ours (ik.axis_cuts, 10,000 targets): mean time per IK BMI (thesis: MOSEK, i7)'
  source: Sec. 5.3.5
  value_source: thesis text
  thesis: 0.25
  check: le
  threshold: 0.25
  unit: s
  kind: timing
- id: grasp_arm.grasps_the_middle
  pipeline: grasp_arm
  metric: seeds.grasp_arm.contact_height_final_m.median
  claim: 'The optimized arm + hand grasp holds the cylinder around its middle (mean |z| of the contacts
    at most a quarter of the half-height 0.1 m). Judged on the median of 5 runs (seed 0 the pipeline''s,
    seeds 1-4 the same tip start with other randomizations of Algorithm 4), so the rule holds in at least
    3 of 5; runs: grasp_arm tables/seeds.csv'
  source: Sec. 5.3.5, Fig. 5-21/5-22
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.025
  unit: m
  kind: claim
- id: grasp_arm.starts_at_the_tip
  pipeline: grasp_arm
  metric: contact_height_initial_m
  claim: The initial grasp holds the cylinder near its tip (mean |z| at least half the half-height; a
    setup check)
  source: Sec. 5.3.5, Fig. 5-21
  value_source: none
  thesis: 0.1
  check: ge
  threshold: 0.05
  unit: m
  kind: check
- id: grasp_arm.eps_improves
  pipeline: grasp_arm
  metric: seeds.grasp_arm.eps_ratio.median
  claim: 'The arm + hand grasp quality improves over the alternation (final over initial exact eps). Judged
    on the median of 5 runs (seed 0 the pipeline''s, seeds 1-4 the same tip start with other randomizations
    of Algorithm 4), so the rule holds in at least 3 of 5; runs: grasp_arm tables/seeds.csv'
  source: Sec. 5.3.5, Fig. 5-23
  value_source: none
  thesis: null
  check: ge
  threshold: 1.000001
  unit: ratio
  kind: claim
- id: grasp_arm.sos_below_exact
  pipeline: grasp_arm
  metric: seeds.grasp_arm.sos_excess_rel_max.max
  claim: 'Arm grasp: the SOS bound stays below the exact eps (Eq. 5.41). Judged on the largest value over
    5 runs (seed 0 the pipeline''s, seeds 1-4 other randomizations), so the rule holds in every run; runs:
    grasp_arm tables/seeds.csv'
  source: Sec. 5.3.5, Fig. 5-23
  value_source: none (a theorem)
  thesis: 0.0
  check: le
  threshold: 1.0e-06
  unit: relative
  kind: claim
- id: grasp_arm.fingertips_on_cylinder
  pipeline: grasp_arm
  metric: seeds.grasp_arm.fk_contact_error_max_m.max
  claim: 'Arm grasp: at every accepted iteration pinocchio FK of the recovered joint angles puts the fingertips
    on the cylinder (converged BMIs are kinematically consistent). Judged on the largest value over 5
    runs (seed 0 the pipeline''s, seeds 1-4 other randomizations), so the rule holds in every run; runs:
    grasp_arm tables/seeds.csv'
  source: Sec. 5.2.2, 5.3.5; App. A.3, Lemma 3
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.001
  unit: m
  kind: claim
- id: grasp_arm.links_outside_cylinder
  pipeline: grasp_arm
  metric: penetration_object_final_m
  claim: 'Arm grasp: no finger link penetrates the cylinder at the final grasp (coal signed distance of
    the hand''s collision boxes; the thesis code has collision avoidance commented out; rule: under 1
    mm)'
  source: this workspace's geometry check of Sec. 5.3.5, Fig. 5-21/5-22
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.001
  unit: m
  kind: check
- id: grasp_arm.time
  pipeline: grasp_arm
  metric: wall_time_s
  claim: 'Arm + hand grasp optimization: wall time (thesis: MOSEK, Intel i7)'
  source: Sec. 5.3.5
  value_source: thesis text ('around 20 minutes')
  thesis: 1200
  check: le
  threshold: 1200
  unit: s
  kind: timing
- id: grasp_arm.penetration
  pipeline: grasp_arm
  metric: penetration_object_max_m
  claim: 'Arm grasp with collision cuts (link spheres kept out of the cylinder in every contact step):
    at the start and the final grasp no arm or hand link is more than 1 mm inside the cylinder (deepest
    pybullet overlap, every row of penetration.csv; beyond the thesis, whose code checked the contact
    points only)'
  source: this workspace's collision avoidance for Sec. 5.3.5, Fig. 5-21/5-22
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.001
  unit: m
  kind: check
- id: grasp_arm.hold_worst_ratio
  pipeline: grasp_arm
  metric: hold.worst_ratio
  claim: 'Arm grasp in pybullet: the optimized grasp holds a larger disturbance than the initial one in
    its worst of 12 directions (+-force, +-torque axes, unit Q_w norm, growing until the cylinder slips
    5 mm or 5 deg; fingers torque-controlled at the planned forces), as the epsilon ratio promises for
    the worst direction (rule fixed before the run: ratio > 1; metrics hold.initial.worst_n,
    hold.optimized.worst_n beside eps_ratio)'
  source: this workspace's hold test of Sec. 5.3.5, Fig. 5-23
  value_source: none
  thesis: null
  check: ge
  threshold: 1.000001
  unit: ratio
  kind: check
- id: posture.humanoid_margin_optimized
  pipeline: posture
  metric: humanoid.margin_optimized_m
  claim: 'Humanoid with a hand on a table: optimized support-region margin vs the thesis''s 27.26 cm (TALOS
    stand-in for Atlas; within 25 %)'
  source: Sec. 5.4.2, Fig. 5-25
  value_source: thesis text
  thesis: 0.2726
  check: rel
  tol: 0.25
  unit: m
  kind: claim
- id: posture.humanoid_margin_ratio
  pipeline: posture
  metric: humanoid.margin_ratio
  claim: 'Humanoid: optimized over initial margin vs the thesis''s 8.29 -> 27.26 cm (within 25 %)'
  source: Sec. 5.4.2, Fig. 5-25
  value_source: thesis text (27.26 / 8.29)
  thesis: 3.29
  check: rel
  tol: 0.25
  unit: ratio
  kind: claim
- id: posture.quadruped_margin_optimized
  pipeline: posture
  metric: quadruped.margin_optimized_m
  claim: 'Quadruped on stepping stones: optimized margin vs the thesis''s 8.07 cm (Solo-12 stand-in for
    Little Dog; within 25 %). Note: 3 feet end on 40 deg facets, steeper than the friction cone, held
    by squeezing forces'
  source: Sec. 5.4.2, Fig. 5-26
  value_source: thesis text
  thesis: 0.0807
  check: rel
  tol: 0.25
  unit: m
  kind: claim
- id: posture.quadruped_margin_ratio
  pipeline: posture
  metric: quadruped.margin_ratio
  claim: 'Quadruped: optimized over initial margin vs the thesis''s 4.2 -> 8.07 cm (within 25 %)'
  source: Sec. 5.4.2, Fig. 5-26
  value_source: thesis text (8.07 / 4.2)
  thesis: 1.92
  check: rel
  tol: 0.25
  unit: ratio
  kind: claim
- id: posture.humanoid_certified_below_exact
  pipeline: posture
  metric: humanoid.certificate_excess_m
  claim: 'Humanoid: the certified eps (Eq. 5.46-5.50) never exceeds the exact support-region margin (certified
    minus exact)'
  source: Sec. 5.4.1, Eq. (5.45)-(5.50)
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 1.0e-06
  unit: m
  kind: claim
- id: posture.quadruped_certified_below_exact
  pipeline: posture
  metric: quadruped.certificate_excess_m
  claim: 'Quadruped: the certified eps never exceeds the exact support-region margin (certified minus
    exact)'
  source: Sec. 5.4.1, Eq. (5.45)-(5.50)
  value_source: none (a theorem)
  thesis: 0
  check: le
  threshold: 1.0e-06
  unit: m
  kind: claim
- id: posture.quadruped_switches_facets
  pipeline: posture
  metric: quadruped.facets_switched
  claim: 'Quadruped: feet switch stone facets during the optimization (facet search, Eq. 5.34-5.36)'
  source: Sec. 5.4.2
  value_source: none
  thesis: null
  check: ge
  threshold: 1
  unit: feet
  kind: claim
- id: posture.humanoid_push_confirms
  pipeline: posture
  metric: humanoid.push_directions_worse
  claim: 'Humanoid, pybullet push test (16 directions): the optimized posture withstands a larger push
    than the initial one in every direction (directions where it is worse)'
  source: this workspace's physics check of Sec. 5.4.2
  value_source: none
  thesis: 0
  check: le
  threshold: 0
  unit: directions
  kind: check
- id: posture.quadruped_push_confirms
  pipeline: posture
  metric: quadruped.push_directions_worse
  claim: 'Quadruped, pybullet push test: the optimized posture withstands a larger push in every direction
    (feet on 40 deg facets need squeezing forces: the joints hold the planned contact forces as feed-forward)'
  source: this workspace's physics check of Sec. 5.4.2
  value_source: none
  thesis: 0
  check: le
  threshold: 0
  unit: directions
  kind: check
- id: posture.humanoid_nlp_time
  pipeline: posture
  metric: humanoid.solve_time_s
  claim: 'Humanoid posture NLP: solve time (thesis: SNOPT, Intel i7)'
  source: Sec. 5.4.2
  value_source: thesis text
  thesis: 35
  check: le
  threshold: 35
  unit: s
  kind: timing
- id: posture.quadruped_nlp_time
  pipeline: posture
  metric: quadruped.solve_time_s
  claim: 'Quadruped posture NLP: solve time (thesis: SNOPT, about 3 minutes)'
  source: Sec. 5.4.2
  value_source: thesis text ('about 3 minutes')
  thesis: 180
  check: le
  threshold: 180
  unit: s
  kind: timing
- id: posture.humanoid_push_worst_direction
  pipeline: posture
  metric: humanoid.push_worst_ratio
  claim: 'Humanoid (TALOS), pybullet push test held with the planned contact forces as feed-forward
    (tau = g - J^T f + PD): the optimized posture withstands a larger push than the initial one
    in its worst direction (the margin is a worst-case radius; ratio of the worst-direction
    failure forces, optimized over initial)'
  source: this workspace's physics check of Sec. 5.4.2 (issue 24)
  value_source: none
  thesis: null
  check: ge
  threshold: 1
  unit: ratio
  kind: check
- id: posture.quadruped_push_worst_direction
  pipeline: posture
  metric: quadruped.push_worst_ratio
  claim: 'Quadruped (Solo-12), pybullet push test held with the planned contact forces as feed-forward
    (tau = g - J^T f + PD): the optimized posture withstands a larger push than the initial one
    in its worst direction (the margin is a worst-case radius; ratio of the worst-direction
    failure forces, optimized over initial)'
  source: this workspace's physics check of Sec. 5.4.2 (issue 24)
  value_source: none
  thesis: null
  check: ge
  threshold: 1
  unit: ratio
  kind: check
- id: walls.optimized_margin_every_knot
  pipeline: walls
  metric: optimized.min_margin_over_mg
  claim: 'The optimized trajectory between the walls has CWS margin no smaller than 70 N at every knot
    (Atlas 175 kg: 0.041 m g; exact Eq. 4.8 margin of the kinematics-computed contacts, not the NLP''s
    eps)'
  source: Sec. 5.5, Fig. 5-27
  value_source: thesis text (70 N on Atlas)
  thesis: 0.041
  check: ge
  threshold: 0.04
  unit: m g
  kind: claim
- id: walls.initial_margin_zero_at_several_knots
  pipeline: walls
  metric: initial.knots_below_1n
  claim: The unoptimized trajectory has zero margin at several knots
  source: Sec. 5.5, Fig. 5-27
  value_source: none ('several')
  thesis: null
  check: ge
  threshold: 2
  unit: knots
  kind: claim
- id: walls.wider_stance_at_start
  pipeline: walls
  metric: optimized.stance_width_m
  claim: The optimized motion starts with a wider stance (first-knot foot distance, optimized over unoptimized)
  source: Sec. 5.5, Fig. 5-28
  value_source: none
  thesis: null
  check: ge
  threshold: 1.000001
  over: initial.stance_width_m
  unit: ratio
  kind: claim
- id: walls.smaller_final_acceleration
  pipeline: walls
  metric: optimized.final_com_acc_mps2
  claim: At the end the optimized motion's acceleration is a lot smaller (optimized over unoptimized;
    'a lot' read as at least 2x)
  source: Sec. 5.5
  value_source: none
  thesis: null
  check: le
  threshold: 0.5
  over: initial.final_com_acc_mps2
  unit: ratio
  kind: claim
- id: walls.final_wrench_at_boundary_unoptimized
  pipeline: walls
  metric: initial.final_margin_n
  claim: At the end the unoptimized trajectory's contact wrench is at the boundary of the CWS (exact margin
    at the last knot below 1 N, the zero of the knots_below_1n row; lands at the next walls rerun, 26.0
    N in the committed knots table)
  source: Sec. 5.5, Fig. 5-27
  value_source: none ('at the boundary')
  thesis: 0.0
  check: le
  threshold: 1.0
  unit: N
  kind: claim
- id: walls.final_wrench_in_middle_optimized
  pipeline: walls
  metric: optimized.final_margin_n
  over: initial.final_margin_n
  claim: 'At the end the optimized trajectory''s contact wrench is in the middle of the CWS: last-knot
    margin, optimized over unoptimized (''in the middle'' vs ''at the boundary'' read as at least 2x;
    lands at the next walls rerun, 74.7 vs 26.0 N in the committed knots tables)'
  source: Sec. 5.5
  value_source: none
  thesis: null
  check: ge
  threshold: 2.0
  unit: ratio
  kind: claim
- id: walls.certified_below_exact
  pipeline: walls
  metric: optimized.certificate_excess_n
  claim: The SOS certificate (Eq. 5.19) inside the trajectory NLP is a lower bound of the exact CWS margin
    at every knot (largest certified minus exact, N)
  source: Sec. 5.5, Eq. (5.19)-(5.21)
  value_source: none (a theorem)
  thesis: 0.0
  check: le
  threshold: 0.001
  unit: N
  kind: claim
- id: walls.penetration
  pipeline: walls
  metric: optimized.max_penetration_m
  claim: 'A kinematic replay of the optimized motion (20 samples per interval, q[i] (+) s v[i+1] dt[i+1])
    keeps every link out of the walls and the floor beyond the contact points: the deepest collision-mesh
    vertex past the wall or floor face that looks at the robot (a half-space test, not pybullet''s shortest
    way out of the wall, kept as optimized.pybullet_depth_m; vertices within 1 cm of an active contact
    point are not measured against its own surface; the thesis code does not model collisions; rule: under
    1 cm)'
  source: this workspace's physics check of Sec. 5.5
  value_source: none
  thesis: 0.0
  check: le
  threshold: 0.01
  unit: m
  kind: check
- id: walls.optimized_time
  pipeline: walls
  metric: solve_time_s
  claim: 'Walls trajectory optimization: solve time of the three phases (the thesis gives none; rule:
    the 10-minute budget of this workspace)'
  source: Sec. 5.5
  value_source: none
  thesis: null
  check: le
  threshold: 600
  unit: s
  kind: timing
- id: walls.nlp_size
  pipeline: walls
  metric: n_vars
  claim: Whole-body NLP size vs the thesis's 13,000 variables on 36-DOF Atlas (TALOS has other DOFs; a
    size comparison)
  source: Sec. 5.5.2
  value_source: thesis text
  thesis: 13000
  check: between
  lo: 6500
  hi: 26000
  unit: vars
  kind: check
- id: walls.dynamic_replay
  pipeline: walls
  metric: dynamic_replay.max_com_error_m
  claim: 'A pybullet dynamic replay of the optimized motion (torque control within the URDF effort
    limits; contact-consistent whole-body inverse dynamics, a QP per step over accelerations and cone
    forces with pinocchio''s mass matrix and RNEA terms, the per-knot planned contact forces of the force
    LP as feed-forward, plus joint PD; hands and feet in contact) tracks
    the plan: largest CoM error over the motion and a 0.5 s hold at the end (a fall gives a large error;
    rule: 5 cm)'
  source: this workspace's physics check of Sec. 5.5
  value_source: none
  thesis: null
  check: le
  threshold: 0.05
  unit: m
  kind: check
- id: walls.dynamic_replay_completed
  pipeline: walls
  metric: dynamic_replay.completed
  claim: 'The pybullet dynamic replay of the optimized motion completes without a fall (CoM within 0.15
    m of the plan and the base within 45 deg of upright until the end of the hold; 1 = completed)'
  source: this workspace's physics check of Sec. 5.5
  value_source: none
  thesis: null
  check: ge
  threshold: 1
  unit: bool
  kind: check
- id: walls.torque_feasible
  pipeline: walls
  metric: optimized.torque_best_ratio_max
  claim: 'The optimized motion is within the robot''s joint effort limits: at every knot some contact-force
    distribution in the linearized friction cones (hand forces bounded as in the plan) makes the free-flyer
    rows of the whole-body inverse dynamics (pinocchio RNEA at the knot, backward-Euler acceleration)
    hold with every joint torque within its URDF effort limit (LP per knot, torques_optimized.csv; the
    largest over the knots of the smallest achievable max_j |tau_j| / limit_j; neither the thesis''s
    walls NLP nor this workspace''s has joint torques, so no controller can track a knot above 1; rule:
    <= 1)'
  source: this workspace's physics check of Sec. 5.5
  value_source: none
  thesis: null
  check: le
  threshold: 1.0
  unit: ratio
  kind: check
- id: lyapunov.superposition_holds
  pipeline: lyapunov
  metric: superposition_residual
  claim: 'The Lyapunov condition on the sustained-contact set is the sum of the free-motion and the two
    impulse conditions (Eq. 6.18-6.21; with Eq. 6.8''s sign, Eq. 6.21 has a sign typo); true by construction:
    dV is linear in lambda in the code''s own polynomials, so this checks the implementation, not the
    thesis'
  source: Sec. 6.2.2, Eq. (6.18)-(6.21)
  value_source: none (an identity)
  thesis: 0.0
  check: le
  threshold: 1.0e-09
  unit: abs
  kind: check
- id: lyapunov.initial_guess_found
  pipeline: lyapunov
  metric: initial_rho_feasible
  claim: 'An initial policy (LQR plus gamma zeta) and Lyapunov function (LQR cost-to-go) with a feasible
    level rho are found. Counterexample (tests/test_lyapunov_counterexample.py): on the impact set with
    p1dot = 0 and p0 = p1 + l < 0, dV0/dp1dot = 2 P12 (p1 + l) < 0 (P12 = 50 here), so Eq. 6.29 gives
    dV = -2 P12 (p1 + l) / m1 > 0, and V0 is unbounded along these states: no rho is feasible'
  source: Sec. 6.3
  value_source: none
  thesis: 1
  check: ge
  threshold: 1
  unit: bool
  kind: claim
- id: lyapunov.trilinear_steps_fail
  pipeline: lyapunov
  metric: thesis_steps.failed_of_3
  claim: 'From the initial guess each of the steps 1-3 of Algorithm 3 fails numerically (the thesis''s
    negative result: SeDuMi numerical problems, MOSEK infeasible). Not run: with no feasible rho there
    are no initial multipliers, so steps 1-2 were never formed (steps_formed = 1: only step 3, infeasible);
    the row needs the three steps formed from a guess with a feasible level'
  source: Sec. 6.3
  value_source: thesis text (3 steps)
  thesis: 3
  check: ge
  threshold: 3
  unit: steps
  kind: claim
  note: not run until a pipeline forms all three steps (metric thesis_steps.failed_of_3, not computed
    yet); steps_failed = 1 counts the one formed step. A 'no' would mean a formed step succeeded
- id: lyapunov.certified
  pipeline: lyapunov
  metric: final.certified
  claim: 'Ours (issue 14): a controller u = K y + b with a Lyapunov certificate that survives every independent
    check (falsification, containment, event-driven and pybullet runs; strict decrease; the certified
    region holds a sublevel set above rho)'
  source: issue 14 (success criterion); Sec. 6.2.2-6.2.3
  value_source: none (the thesis has no certificate)
  thesis: null
  check: ge
  threshold: 1
  unit: bool
  kind: check
- id: lyapunov.trace_grows
  pipeline: lyapunov
  metric: final.trace_G
  over: initial.trace_G
  claim: 'Ours: Algorithm 3 enlarges trace G_O beyond its initial value (by more than the alternation
    tolerance sos.rel_tol = 1e-3)'
  source: issue 14; Algorithm 3
  value_source: none
  thesis: null
  check: ge
  threshold: 1.001
  unit: ratio
  kind: check
- id: lyapunov.falsification_clean
  pipeline: lyapunov
  metric: falsification.counterexamples
  claim: 'Ours: sampled falsification of the final certificate finds no state with dV > 1e-8 (V >= rho,
    every mode, impacts over the impulse range)'
  source: issue 14 (independent checks)
  value_source: none
  thesis: null
  check: le
  threshold: 0
  unit: states
  kind: check
- id: lyapunov.falsification_samples
  pipeline: lyapunov
  metric: falsification.samples
  claim: 'Ours: at least 1e6 sampled states in every mode (fewest over the modes; a mode whose domain
    holds no state with V >= rho inside the certified region gets none)'
  source: issue 14 (>= 1e6 states per mode)
  value_source: none
  thesis: null
  check: ge
  threshold: 1000000
  unit: states
  kind: check
- id: lyapunov.region_sealed
  pipeline: lyapunov
  metric: certificate.level_in_region
  over: final.rho
  claim: 'Ours: the certified ball contains a sublevel set {V <= c} with c > rho (otherwise runs can leave
    the region where dV <= 0 was proven, and the certificate proves nothing)'
  source: this workspace (region variants of issue 14)
  value_source: none
  thesis: null
  check: ge
  threshold: 1.0
  unit: ratio
  kind: check
- id: lyapunov.containment_eq6_12
  pipeline: lyapunov
  metric: containment.eig_margin
  claim: 'Ours: the final certificate satisfies Eq. 6.12 (V <= rho implies x^T G_O x <= 1): smallest eigenvalue
    of the containment''s S-procedure matrix, >= 0'
  source: Sec. 6.2.1, Eq. (6.12)
  value_source: none
  thesis: 0.0
  check: ge
  threshold: 0.0
  unit: eigenvalue
  kind: check
- id: lyapunov.sim_converged
  pipeline: lyapunov
  metric: sim.converged_frac
  claim: 'Ours: every event-driven run (>= 200) enters {V <= rho}, stays, and ends in the outer ellipsoid'
  source: issue 14 (independent checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 1.0
  unit: fraction
  kind: check
- id: lyapunov.sim_complete
  pipeline: lyapunov
  metric: sim.incomplete_runs
  claim: 'Ours: every event-driven run reaches the end time (no run stopped by the event limit; a stalled
    run is a simulator failure, not a verdict on the certificate)'
  source: this workspace (13 of 200 runs stalled at the friction limit before the fix)
  value_source: none
  thesis: null
  check: le
  threshold: 0
  unit: runs
  kind: check
- id: lyapunov.pybullet_converged
  pipeline: lyapunov
  metric: pybullet.converged_frac
  claim: 'Ours: every pybullet run (prismatic joints, sensed contact force) enters {V <= rho}, stays,
    and ends in the outer ellipsoid'
  source: issue 14 (independent checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 1.0
  unit: fraction
  kind: check
- id: lyapunov.stick_follows_from_slides
  pipeline: lyapunov
  metric: falsification.free_stick_counterexamples
  claim: 'Eq. 6.25-6.26: the sticking condition follows from the two sliding conditions (dV is affine
    in the friction force): the final certificate imposes only slide+, slide-, impact1, impact2, and
    the sampled free-stick states (V >= rho, falsification.free_stick_samples of them) show no dV > 1e-8'
  source: Sec. 6.2.2, Eq. (6.25)-(6.26)
  value_source: none (a derivation)
  thesis: 0
  check: le
  threshold: 0
  unit: states
  kind: check
  note: judged on this workspace's final certificate (final.certified = 0 in the committed run), so
    a check row, not a thesis claim
- id: lyapunov.region_sealed_twice
  pipeline: lyapunov
  metric: final.region_sealed
  claim: 'Ours (issue 25): the certified region is sealed, decided twice: an SDP proves V >= c > rho on
    every physical state outside the region (c = final.level_sealed), and the lowest V over >= 1e6
    sampled physical points on the region boundary (sealing.sampled_min_V) exceeds rho too'
  source: issue 25 (honest checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 1
  unit: bool
  kind: check
- id: lyapunov.falsification_samples_nonempty_modes
  pipeline: lyapunov
  metric: falsification.samples_min_nonempty_mode
  claim: 'Ours (issue 25): every falsification mode gets >= 1e6 sampled states with V >= rho in the
    region, or is proven empty there by an SDP (its upper bound on V below rho; listed in
    falsification.vacuous_modes, reported vacuous, not confirmed); fewest samples over the non-empty
    modes'
  source: issue 25 (honest checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 1000000
  unit: states
  kind: check
- id: lyapunov.sim_started_outside
  pipeline: lyapunov
  metric: sim.started_outside_frac
  claim: 'Ours (issue 25): at least half of the event-driven runs start with V(0) >= rho, on the boundary
    layer of the certified set (inside the region, below the sealed level when sealed)'
  source: issue 25 (honest checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 0.5
  unit: fraction
  kind: check
- id: lyapunov.pybullet_started_outside
  pipeline: lyapunov
  metric: pybullet.started_outside_frac
  claim: 'Ours (issue 25): at least half of the pybullet runs start with V(0) >= rho, on the boundary
    layer of the certified set'
  source: issue 25 (honest checks)
  value_source: none
  thesis: null
  check: ge
  threshold: 0.5
  unit: fraction
  kind: check
