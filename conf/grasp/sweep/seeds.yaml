# @package _global_
# Issue 20: the sequential-SDP cases of the grasp pipeline from 5 starts each (seed 0 = the
# pipeline's own start), judged on the median (= the rule holds in at least 3 of 5 runs).
hydra:
  sweeper:
    params:
      seeds.case: force_closure,sphere_lin,sphere_lin_thesis,polyhedron
      seeds.seed: 0,1,2,3,4
