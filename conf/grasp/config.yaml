# Section 5.3: force-closure grasp synthesis and optimization (experimental pipeline).
defaults:
  - grasp_schema
  - profile: full
  - _self_

out_dir: results/grasp

hydra:
  run:
    dir: outputs/grasp/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/grasp/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
