# @package _global_
optimization:
  alternation_iterations: 10
  binary_search_steps: 8
