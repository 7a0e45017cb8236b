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
