# @package _global_
# Small sizes for tests: same code path.
table:
  num_random_sets: 2
  soc_max_edges: 16
  sos_refine_soc: false
