# One point of the synthesis scalability sweep (thesis Fig. 5-9 to 5-11).
# Schema and range checks: experiments/grasp_scaling.py (ScalingConfig).
# Sweeps: python -m experiments.grasp_scaling --multirun +sweep=contacts (or facets);
# on a SLURM cluster add hydra/launcher=submitit_slurm.
defaults:
  - grasp_scaling_schema
  - override hydra/launcher: joblib
  - _self_

out_dir: results/grasp_scaling
sweep: single
num_contacts: 4
num_facets: 30
seed: 0
mu: 1.0
num_edges: 4
radius: 0.05          # m, circumscribed radius of the random polyhedra
max_iterations: 100   # linearized SDP iterations of the sequential SDP (per restart)
restarts: 2           # randomized restarts of Algorithm 4 (the thesis code used 3)

hydra:
  run:
    dir: outputs/grasp_scaling/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/grasp_scaling/${sweep}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
