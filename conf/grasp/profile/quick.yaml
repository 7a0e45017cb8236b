# @package _global_
synthesis:
  seeds: [0, 1, 2]
optimization:
  alternation_iterations: 2
  soc_alternation_iterations: 1
  soc_time_limit_s: 30.0
  binary_search_steps: 1
scaling:
  enabled: false
