# @package _global_
# Thesis scale (default).
table:
  num_random_sets: 20
  soc_max_edges: 32
  sos_refine_soc: true
