# @package _global_
optimization:
  alternation_iterations: 40    # stops earlier once an iteration gains < 0.1 %
  soc_alternation_iterations: 60  # ends by stalling (patience 2) after about 37
  binary_search_steps: 12
