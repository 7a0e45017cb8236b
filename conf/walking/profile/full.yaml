# @package _global_
# Thesis scale (default): 397 knots on flat ground, 272 on the cinderblocks.
flat:
  num_steps: 14
