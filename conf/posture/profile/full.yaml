# @package _global_
push:
  n_directions: 16
  refine: true
