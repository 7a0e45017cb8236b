# @package _global_
# The thesis code's 12 knots and contact sequence (testAtlasTrapStepping3, 1-based): right foot
# off 3 on 4, left hand off 5 on 6, left foot off 7 on 8, right foot off 9 on 10, hands off 11.
# Here 0-based inclusive stances. Regions: the soles start behind x = 0.05 m and end beyond
# x = 0.15 m (each foot advances at least 0.3 m).
sequence:
  num_knots: 12
  stances:
    right_foot: [[0, 1], [3, 7], [9, 11]]
    left_hand: [[0, 3], [5, 9]]
    left_foot: [[0, 5], [7, 11]]
    right_hand: [[0, 9]]
  regions:
    right_foot: [[-.inf, 0.05], [-.inf, .inf], [0.15, .inf]]
    left_foot: [[-.inf, 0.05], [0.15, .inf]]
  advance: 0.35
nlp:
  fixed_multipliers: false
  max_iter: 1000
# The collision rows (conf/walls/config.yaml `collision`) stay off in the full profile: with
# them (screen 0.3 m, 3 samples per interval), phase 3 of the 12-knot motion ran to IPOPT's
# max_iter 1000 (1864 s CPU, 2026-12-22) with the objective flat at -3.58296 from iteration ~700
# and the constraint violation oscillating around 1e-3 (certificate at knot 4: 3.5e-4), so the
# committed run is the motion without them; its clearance replay measures how deep the links
# go (walls.penetration). The quick profile keeps them on.
collision:
  enabled: false
