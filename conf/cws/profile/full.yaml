# @package _global_
# Thesis scale (default).
table:
  num_random_sets: 20
  soc_max_edges: 64
  soc_rtol: 1.0e-3
  sos_refine_soc: true
