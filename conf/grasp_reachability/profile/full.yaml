# @package _global_
# 10,000 targets in 8 shards (joblib, 2 at a time), the thesis-formulation comparison on the
# first 300.
samples: 10000
shards: 8
thesis_samples: 300
run_missing_shards: false
hydra:
  sweeper:
    params:
      shard: range(0,8)
