# Thesis claims and reference values, one entry per row of results/summary.md.
# check: how "ours" is judged against the claim
#   le: ours <= threshold          ge: ours >= threshold
#   rel: |ours - thesis| <= tol * |thesis|    abs: |ours - thesis| <= tol
claims:
  - id: cws.fig3_4_slice_is_support_region
    pipeline: cws
    metric: fig3_4_max_vertex_error_m
    claim: "Flat ground, large friction: the CWS slice through the gravity wrench equals the support region after scaling and rotation"
    source: "Fig. 3-4, p. 31 (Sec. 3.3)"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: m
  - id: cws.margin_frame_invariant
    pipeline: cws
    metric: frame_invariance_max_rel
    claim: "The CWS margin does not depend on the choice of coordinate frame"
    source: "Eq. (3.14), p. 33"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: relative
  - id: cws.sos_is_lower_bound
    pipeline: cws
    metric: sos_excess_max_rel
    claim: "The SOS certificate (Eq. 5.19) is a lower bound of the CWS margin (excess above the exact value, relative)"
    source: "Sec. 5.1, Eq. (5.19)"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: relative
  - id: cws.sos_gap_small
    pipeline: cws
    metric: sos_gap_max_rel
    claim: "With quadratic multipliers the SOS bound is close to the exact margin (gap relative to the margin; the thesis code's grasp experiments were 0.2-1.2 % below)"
    source: "Sec. 5.1; Fig. 5-16"
    thesis: 0.012
    check: le
    threshold: 0.03
    unit: relative
  - id: cws.soc_sos_below_bracket
    pipeline: cws
    metric: sos_soc_above_upper_max
    claim: "The SOS bound with second-order cones (Eq. 5.20) stays below the circumscribed-linearization upper bound of the true margin"
    source: "Sec. 5.1, Eq. (5.20)"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: N (margin units)
  - id: cws.support_region_margin_oracle
    pipeline: cws
    metric: oracle_max_abs_error
    claim: "The support region margin is the CWS margin on the slice of Eq. (5.45): double description agrees with an independent LP projection"
    source: "Eq. (5.43)-(5.45), p. 113"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: m
  # ------------------------------------------------------------------ chapter 4 (walking)
  - id: walking.flat_knots
    pipeline: walking
    metric: flat.cws_polytope.n_knots
    claim: "Flat-ground walk size: 397 knots"
    source: "Sec. 4.3.1, p. 55"
    thesis: 397
    check: abs
    tol: 0
    unit: knots
  - id: walking.terrain_knots
    pipeline: walking
    metric: terrain.cws_polytope.n_knots
    claim: "Terrain walk size: 272 knots"
    source: "Sec. 4.3.2, p. 59"
    thesis: 272
    check: abs
    tol: 0
    unit: knots
  - id: walking.flat_cws_close_to_zmp
    pipeline: walking
    metric: flat.cws_vs_zmp_rms_com_m
    claim: "On flat ground the CWS planner's CoM path is very similar to the ZMP planner's (RMS distance, worse of the two CoM regions)"
    source: "Fig. 4-5, 4-7"
    thesis: 0.0
    check: le
    threshold: 0.05
    unit: m
  - id: walking.flat_margin_spikes_in_double_support
    pipeline: walking
    metric: flat.cws_polytope.margin_double_over_single
    claim: "Flat-ground CWS margin is larger in double support (median double / median single support)"
    source: "Fig. 4-6"
    thesis: 1.0
    check: ge
    threshold: 1.0
    unit: ratio
  - id: walking.terrain_zmp_negative_margin
    pipeline: walking
    metric: terrain.zmp.negative_margin_knots
    claim: "On the cinderblocks the ZMP plan has negative CWS margin at some knots"
    source: "Fig. 4-10a"
    thesis: 1
    check: ge
    threshold: 1
    unit: knots
  - id: walking.terrain_zmp_friction_violation
    pipeline: walking
    metric: terrain.zmp.max_friction_violation
    claim: "The ZMP plan's contact forces leave the friction cones (minimal relaxation of the second-order cones)"
    source: "Fig. 4-10b"
    thesis: 1
    check: ge
    threshold: 1.0e-3
    unit: N
  - id: walking.terrain_cws_polytope_margin_positive
    pipeline: walking
    metric: terrain.cws_polytope.min_margin
    claim: "CWS plan (polytope CoM region) keeps a positive margin at every knot on the cinderblocks (planner.min_margin = 5 N; with Eq. 4.9's literal bound 0 the minimum is ~1e-9 N, on the boundary)"
    source: "Fig. 4-11"
    thesis: 0.0
    check: ge
    threshold: 1.0e-6
    unit: N
  - id: walking.terrain_cws_ellipsoid_margin_positive
    pipeline: walking
    metric: terrain.cws_ellipsoid.min_margin
    claim: "CWS plan (ellipsoidal CoM region) keeps a positive margin at every knot on the cinderblocks (planner.min_margin = 5 N; see the polytope row)"
    source: "Fig. 4-11"
    thesis: 0.0
    check: ge
    threshold: 1.0e-6
    unit: N
  - id: walking.terrain_cws_polytope_friction_ok
    pipeline: walking
    metric: terrain.cws_polytope.max_friction_violation
    claim: "CWS plan (polytope region): contact forces inside the friction cones"
    source: "Fig. 4-12a"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: N
  - id: walking.terrain_cws_ellipsoid_friction_ok
    pipeline: walking
    metric: terrain.cws_ellipsoid.max_friction_violation
    claim: "CWS plan (ellipsoidal region): contact forces inside the friction cones"
    source: "Fig. 4-12b"
    thesis: 0.0
    check: le
    threshold: 1.0e-6
    unit: N
  - id: walking.terrain_cws_polytope_less_sway
    pipeline: walking
    metric: terrain.cws_polytope.com_y_std_over_zmp
    claim: "The CWS CoM path (polytope region) sways less in y than the ZMP path (std of CoM y, ratio)"
    source: "Fig. 4-14a"
    thesis: 1.0
    check: le
    threshold: 1.0
    unit: ratio
  - id: walking.terrain_cws_ellipsoid_less_sway
    pipeline: walking
    metric: terrain.cws_ellipsoid.com_y_std_over_zmp
    claim: "The CWS CoM path (ellipsoidal region) sways less in y than the ZMP path (std of CoM y, ratio)"
    source: "Fig. 4-14b"
    thesis: 1.0
    check: le
    threshold: 1.0
    unit: ratio
  - id: walking.flat_polytope_time
    pipeline: walking
    metric: flat.cws_polytope.solve_time_s
    claim: "Flat walk, polytope region: solve time (thesis: Intel i7 + MOSEK; ours: 2 cores + Clarabel)"
    source: "Sec. 4.3.1"
    thesis: 9.0
    check: le
    threshold: 9.0
    unit: s
  - id: walking.flat_ellipsoid_time
    pipeline: walking
    metric: flat.cws_ellipsoid.solve_time_s
    claim: "Flat walk, ellipsoidal region: solve time"
    source: "Sec. 4.3.1"
    thesis: 6.2
    check: le
    threshold: 6.2
    unit: s
  - id: walking.terrain_polytope_time
    pipeline: walking
    metric: terrain.cws_polytope.solve_time_s
    claim: "Terrain walk, polytope region: solve time"
    source: "Sec. 4.3.2"
    thesis: 9.0
    check: le
    threshold: 9.0
    unit: s
  - id: walking.terrain_ellipsoid_time
    pipeline: walking
    metric: terrain.cws_ellipsoid.solve_time_s
    claim: "Terrain walk, ellipsoidal region: solve time"
    source: "Sec. 4.3.2"
    thesis: 5.6
    check: le
    threshold: 5.6
    unit: s
