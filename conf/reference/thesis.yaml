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
  # ---------------------------------------------------------------- Sec. 5.3: grasps
  - id: grasp.force_closure_all_geometries
    pipeline: grasp
    metric: force_closure.found_count
    claim: "Force-closure contacts are found on the sphere, ellipsoid, polyhedron (facets not prescribed) and cylinder with both cone models (8 cases)"
    source: "Fig. 5-8"
    thesis: 8
    check: ge
    threshold: 8
    unit: grasps
  - id: grasp.sphere_contacts_spread_evenly
    pipeline: grasp
    metric: sphere_lin.contact_angle_spread_deg
    claim: "Bilinear alternation spreads the 3 sphere contacts evenly (largest deviation of a pairwise angle from 120 degrees)"
    source: "Fig. 5-15"
    thesis: 0
    check: le
    threshold: 10
    unit: deg
  - id: grasp.sphere_eps_never_decreases
    pipeline: grasp
    metric: sphere_lin.eps_monotone
    claim: "The epsilon metric (SOS bound and exact) never decreases over alternation iterations (1 = holds)"
    source: "Fig. 5-16"
    thesis: 1
    check: ge
    threshold: 1
    unit: bool
  - id: grasp.sphere_eps_grows
    pipeline: grasp
    metric: sphere_lin.eps_ratio
    claim: "Bilinear alternation improves the grasp: final over initial exact epsilon"
    source: "Fig. 5-16"
    thesis: 1
    check: ge
    threshold: 1.05
    unit: ratio
  - id: grasp.sos_below_exact
    pipeline: grasp
    metric: sphere_lin.sos_excess_rel_max
    claim: "The SOS certificate (Eq. 5.41) is a lower bound of the exact epsilon (excess above it, relative, at solver tolerance)"
    source: "Fig. 5-16"
    thesis: 0
    check: le
    threshold: 1.0e-6
    unit: relative
  - id: grasp.sos_gap_small
    pipeline: grasp
    metric: sphere_lin.sos_gap_rel_max
    claim: "The gap between the SOS lower bound and the exact epsilon is small (largest relative gap over the iterations)"
    source: "Fig. 5-16"
    thesis: 0.012
    check: le
    threshold: 0.03
    unit: relative
  - id: grasp.soc_sos_below_exact
    pipeline: grasp
    metric: sphere_soc.sos_excess_rel_max
    claim: "Second-order cones: the SOS bound (Eq. 5.42) stays below the exact epsilon (upper end of its bracket)"
    source: "Fig. 5-17"
    thesis: 0
    check: le
    threshold: 1.0e-6
    unit: relative
  - id: grasp.soc_eps_grows
    pipeline: grasp
    metric: sphere_soc.eps_ratio
    claim: "Second-order cones: bilinear alternation improves the sphere grasp (final over initial)"
    source: "Fig. 5-17"
    thesis: 1
    check: ge
    threshold: 1.0
    unit: ratio
  - id: grasp.polyhedron_facets_change
    pipeline: grasp
    metric: polyhedron.facets_changed
    claim: "Binary search on the diamond moves contacts to other facets (contacts whose facet changed)"
    source: "Fig. 5-18, 5-19"
    thesis: 1
    check: ge
    threshold: 1
    unit: contacts
  - id: grasp.polyhedron_eps_grows
    pipeline: grasp
    metric: polyhedron.eps_ratio
    claim: "Binary search on the diamond improves the grasp: final over initial exact epsilon"
    source: "Fig. 5-20"
    thesis: 1
    check: ge
    threshold: 1.05
    unit: ratio
  - id: grasp.scaling_time_linear_in_contacts
    pipeline: grasp
    metric: scaling.contacts_time_r2
    claim: "Time per SDP grows linearly with the number of contacts (R^2 of a line through the mean time per SDP, 3 to 10 contacts)"
    source: "Fig. 5-10"
    thesis: 1
    check: ge
    threshold: 0.9
    unit: R^2
  - id: grasp.scaling_calls_flat_in_contacts
    pipeline: grasp
    metric: scaling.contacts_sdp_calls_ratio
    claim: "The number of SDP calls stays almost constant with the number of contacts (largest over smallest median)"
    source: "Fig. 5-9"
    thesis: 1
    check: le
    threshold: 3
    unit: ratio
  - id: grasp.scaling_flat_in_facets
    pipeline: grasp
    metric: scaling.facets_time_ratio
    claim: "Time per SDP stays almost constant with the number of facets (100 over 10 facets, 4 contacts)"
    source: "Fig. 5-11"
    thesis: 1
    check: le
    threshold: 1.5
    unit: ratio
  - id: grasp.sphere_alternation_time
    pipeline: grasp
    metric: sphere_lin.wall_time_s
    claim: "Sphere bilinear alternation: wall time (thesis: MOSEK on an i7)"
    source: "Sec. 5.3.5"
    thesis: 172
    check: le
    threshold: 172
    unit: s
  - id: grasp.polyhedron_binary_search_time
    pipeline: grasp
    metric: polyhedron.wall_time_s
    claim: "Diamond binary search: wall time (thesis: about an hour with MOSEK)"
    source: "Sec. 5.3.5"
    thesis: 3600
    check: le
    threshold: 3600
    unit: s
  # ---------------------------------------------------------------- Sec. 5.4: postures
  - id: posture.humanoid_margin_grows
    pipeline: posture
    metric: humanoid.margin_ratio
    claim: "Humanoid (TALOS for Atlas) with a hand on a table: posture optimization enlarges the support-region margin substantially (optimized over initial; thesis 8.29 -> 27.26 cm)"
    source: "Sec. 5.4, Fig. 5-25"
    thesis: 3.29
    check: ge
    threshold: 2.0
    unit: ratio
  - id: posture.quadruped_margin_grows
    pipeline: posture
    metric: quadruped.margin_ratio
    claim: "Quadruped (Solo-12 for Little Dog) on stepping stones: the margin grows substantially (thesis 4.2 -> 8.07 cm)"
    source: "Sec. 5.4, Fig. 5-26"
    thesis: 1.92
    check: ge
    threshold: 1.5
    unit: ratio
  - id: posture.humanoid_certified_below_exact
    pipeline: posture
    metric: humanoid.certificate_excess_m
    claim: "Humanoid: the certified eps (Eq. 5.46-5.50) never exceeds the exact support-region margin (certified minus exact)"
    source: "Eq. (5.45)-(5.50)"
    thesis: 0
    check: le
    threshold: 1.0e-6
    unit: m
  - id: posture.quadruped_certified_below_exact
    pipeline: posture
    metric: quadruped.certificate_excess_m
    claim: "Quadruped: the certified eps never exceeds the exact support-region margin (certified minus exact)"
    source: "Eq. (5.45)-(5.50)"
    thesis: 0
    check: le
    threshold: 1.0e-6
    unit: m
  - id: posture.quadruped_switches_facets
    pipeline: posture
    metric: quadruped.facets_switched
    claim: "Quadruped: feet switch stone facets during the optimization (facet searched, Eq. 5.34-5.36)"
    source: "Sec. 5.4"
    thesis: 1
    check: ge
    threshold: 1
    unit: feet
  - id: posture.humanoid_push_agrees
    pipeline: posture
    metric: humanoid.push_ratio
    claim: "Humanoid, pybullet push test (16 directions): the optimized posture withstands a larger push than the initial one (optimized over initial)"
    source: "Sec. 5.4 (physics check of this workspace)"
    thesis: 1
    check: ge
    threshold: 1.0
    unit: ratio
  - id: posture.quadruped_push_agrees
    pipeline: posture
    metric: quadruped.push_ratio
    claim: "Quadruped, pybullet push test: the optimized posture withstands a larger push (holds only barely: feet on 40 deg facets need squeezing forces stiff joint holding does not make)"
    source: "Sec. 5.4 (physics check of this workspace)"
    thesis: 1
    check: ge
    threshold: 1.0
    unit: ratio
  - id: posture.humanoid_nlp_time
    pipeline: posture
    metric: humanoid.solve_time_s
    claim: "Humanoid posture NLP: solve time (thesis: SNOPT)"
    source: "Sec. 5.4"
    thesis: 35
    check: le
    threshold: 35
    unit: s
  - id: posture.quadruped_nlp_time
    pipeline: posture
    metric: quadruped.solve_time_s
    claim: "Quadruped posture NLP: solve time (thesis: about 3 minutes)"
    source: "Sec. 5.4"
    thesis: 180
    check: le
    threshold: 180
    unit: s
