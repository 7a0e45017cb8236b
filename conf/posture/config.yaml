# Section 5.4: static posture optimization (TALOS with a hand support, Solo-12 on stones).
# Schema and range checks: experiments/posture.py (PostureConfig).
defaults:
  - posture_schema
  - profile: full
  - _self_

out_dir: results/posture
humanoid:
  robot: talos
  support: table        # or wall
  mu_ground: 1.0
  mu_hand: 0.5
  max_force: 200.0      # N, the hand's bounded force polytope (thesis)
  num_edges: 4
quadruped:
  robot: solo12
  mu: 0.8
  num_edges: 4
  stone_xy: [0.21, 0.16]
  com_offset: [0.03, 0.11]

hydra:
  run:
    dir: outputs/posture/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/posture/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
