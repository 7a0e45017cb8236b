# @package _global_
# Issue 20: the arm grasp with seeds 1-4 (the pipeline's own run is seed 0), each job the whole
# pipeline into <out_dir>/s<seed>; the run of seed 0 collects them and its claim rows are
# judged on the median of the 5 (= the rule holds in at least 3 of 5 runs).
seeds:
  job: true
start:
  seed: 0        # the pipeline's tip start (seed 0's): the runs differ in Algorithm 4's directions
hydra:
  sweeper:
    params:
      seed: 1,2,3,4
