# @package _global_
# The same code path, smaller: 5 knots (right foot off at knot 2, lands further forward; left
# hand off at 2), multipliers fixed at their phase-2 values in phase 3.
sequence:
  num_knots: 5
  stances:
    right_foot: [[0, 1], [3, 4]]
    left_hand: [[0, 1], [3, 4]]
    left_foot: [[0, 4]]
    right_hand: [[0, 4]]
  regions:
    right_foot: [[-.inf, 0.05], [0.1, .inf]]
    left_foot: [[-.inf, 0.05]]
  advance: 0.05
nlp:
  duration: [0.8, 1.2]
  fixed_multipliers: true
  max_iter: 300
verify:
  replay_samples: 2
