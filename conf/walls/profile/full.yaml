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
  max_cpu_time: 3600.0
# Beyond the thesis: every link kept off the walls and the floor in phase 3 (conf/walls/config.yaml
# `collision`), with sphere-face pairs screened at 0.15 m: with the quick profile's 0.3 m,
# phase 3 ran to max_iter 1000 unconverged (objective flat, violation ~1e-3; 2026-12-22).
collision:
  enabled: true
  screen: 0.15
