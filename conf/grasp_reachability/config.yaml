# Section 5.3.5: reachability of targets in a box by IK as BMIs (Fig. 5-12, 5-13).
# Schema and range checks: experiments/grasp_reachability.py (ReachabilityConfig).
#   python -m experiments.grasp_reachability --multirun   # the shards (sweep set by the profile)
#   python -m experiments.grasp_reachability              # collect, boundary, tables, figures
# On a SLURM cluster add hydra/launcher=submitit_slurm to the multirun (joblib here uses every
# core; hydra.launcher.n_jobs=N to limit it; the launcher settings stay out of this file so any
# launcher composes with it).
defaults:
  - grasp_reachability_schema
  - robot: ur5
  - _self_
  - profile: full      # after _self_: a profile overrides the defaults below
  - override hydra/launcher: joblib

out_dir: results/grasp_reachability
shards_dir: outputs/grasp_reachability_shards   # one JSON per shard (git-ignored), read by the plain run
samples: 10000        # targets in the box (thesis: 10,000)
seed: 0               # targets and the randomization of Algorithm 4 (seed + target index)
shards: 8             # the multirun's jobs; the profile's sweep must be shard=range(0,<shards>)
shard: null           # a job's shard; null = the collecting run
run_missing_shards: false
thesis_samples: 0     # first targets also solved with the thesis code's formulation (no axis cuts)
ik:
  tol: 1.0e-3         # rank gap (thesis code res_tol)
  alpha: 0.01         # randomization scale (thesis code)
  max_iterations: 200 # per restart (thesis code)
  restarts: 3         # thesis code: 3 trials
  stall_iterations: null  # or n: abandon a restart whose gap stopped improving for n iterations
  axis_cuts: true     # the joint-axis equalities (valid, not in the thesis code)
ipopt:
  starts: 5           # random starts of the reach check (plus the BMI's angles when it has them)
  reach_tol_m: 1.0e-5 # IPOPT "reached" below this distance (reached targets: <= 2.3e-6 m)
  boundary_grid: 12   # directions per axis of the reach-boundary grid
  boundary_starts: 3  # random starts per boundary ray (plus the solved neighbours')

hydra:
  run:
    dir: outputs/grasp_reachability/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/grasp_reachability/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
