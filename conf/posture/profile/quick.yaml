# @package _global_
push:
  n_directions: 4
  refine: false
  ramp_rate: 1.0
