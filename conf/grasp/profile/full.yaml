# @package _global_
optimization:
  alternation_iterations: 20
  soc_alternation_iterations: 4
  binary_search_steps: 8
