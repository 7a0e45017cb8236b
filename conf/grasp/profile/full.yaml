# @package _global_
optimization:
  alternation_iterations: 40    # stops earlier once an iteration gains < 0.1 %
  soc_alternation_iterations: 100  # or earlier by patience (2 idle iterations)
  binary_search_steps: 12
