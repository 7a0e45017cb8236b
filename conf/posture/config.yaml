# Section 5.4: static posture optimization (TALOS with a hand support, Solo-12 on stones).
# Schema: experiments/posture_config.py (PostureConfig), derived from cwslib.robots.RobotSpec and
# cwslib.posture.TerrainSpec, whose __post_init__ hold the range checks. Each case is a robot on
# a terrain, chosen from the config groups conf/posture/robot and conf/posture/terrain, e.g.
#   python -m experiments.posture robot@quadruped.robot=go1 terrain@humanoid.terrain=wall
defaults:
  - posture_schema
  - robot@humanoid.robot: talos
  - terrain@humanoid.terrain: table
  - robot@quadruped.robot: solo12
  - terrain@quadruped.terrain: stones
  - profile: full
  - _self_

out_dir: results/posture
humanoid:
  num_edges: 4
quadruped:
  num_edges: 4

hydra:
  run:
    dir: outputs/posture/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/posture/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
