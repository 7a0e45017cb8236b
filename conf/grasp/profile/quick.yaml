# @package _global_
synthesis:
  seeds: [0, 1, 2]
optimization:
  alternation_iterations: 2
  binary_search_steps: 1
