# @package _global_
# Arm fixed, hand only, a few alternations (the tests).
move_arm: false
start:
  starts: 4
alternation:
  max_iterations: 2
  time_limit_s: null
seeds:
  enabled: false
