# Chapter 3: contact wrench set, margin (Eq. 4.8), SOS lower bound (Eq. 5.19/5.20).
# Schema and range checks: experiments/cws.py (CwsConfig). Override on the command line,
# e.g. `python -m experiments.cws contacts.mu=0.3 profile=quick`.
defaults:
  - cws_schema
  - profile: full
  - _self_

out_dir: results/cws
seed: 0
mass: 90.27          # TALOS free-flyer mass (kg), the Atlas stand-in
Q_w: null            # disturbance metric; null = identity (chapter 4 default)

contacts:
  mu: 0.7
  num_edges: 4
  hand_max_force: 200.0   # N, bounded hand contact (thesis Sec. 5.4.2)

foot:
  half_length: 0.1
  half_width: 0.05

fig3_4:
  mu: 10.0                # "large friction"
  left_foot: [0.0, 0.12]
  right_foot: [0.15, -0.12]

fig3_5:
  left_block: [0.0, 0.12, 0.2]
  right_block: [0.35, -0.12, 0.35]
  block_pitch_deg: 15.0
  hand: [0.6, 0.25, 1.1]
  hand_normal: [-1.0, 0.0, 0.0]
  com: [0.2, 0.0, 1.0]
  com_acc: [0.5, 0.0, 0.0]
  slice_axes: [0, 4]      # wrench indices of the slice plane (f_x, tau_y)

hydra:
  run:
    dir: outputs/cws/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/cws/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
