# @package _global_
# A few targets for the tests; the plain run solves its shards itself.
samples: 40
shards: 2
thesis_samples: 6
run_missing_shards: true
shards_dir: outputs/grasp_reachability_shards_quick  # never inside results/
ik:
  stall_iterations: 10
ipopt:
  starts: 3
  boundary_grid: 3
  boundary_starts: 2
hydra:
  sweeper:
    params:
      shard: range(0,2)
