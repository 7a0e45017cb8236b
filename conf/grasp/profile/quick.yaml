# @package _global_
synthesis:
  seeds: [0, 1, 2]
optimization:
  alternation_iterations: 2
  soc_alternation_iterations: 0   # Fig. 5-17 skipped (tests/test_grasp_optimize.py covers it)
  binary_search_steps: 1
  extra_sphere_cases: false
  thesis_step2_case: false
  diamond_alternation_iterations: 0
  best_grasp_starts: 0
scaling:
  enabled: false
seeds:
  enabled: false
