# Chapter 4: CWS walking planner vs ZMP planner on flat ground and the DRC cinderblocks.
# Schema and range checks: experiments/walking.py (WalkingConfig).
defaults:
  - walking_schema
  - profile: full
  - _self_

out_dir: results/walking
grounds: [flat, terrain]

robot:                 # TALOS stands in for Atlas; any URDF works
  urdf: talos_data/robots/talos_reduced.urdf
  srdf: talos_data/srdf/talos.srdf
  reference_posture: half_sitting
  left_sole_frame: left_sole_link
  right_sole_frame: right_sole_link
  foot_geometry_urdf: talos_data/robots/talos_reduced_box.urdf
  foot_link: leg_left_6_link

planner:
  num_edges: 4
  polytope_half_size: [0.3, 0.3, 0.1]     # CoM box about the mean sole + nominal height
  ellipsoid_semi_axes: [0.35, 0.35, 0.12]
  cam_weight: 30.0          # c_s of Eq. (4.36)
  margin_weight: 10.0       # c_eps
  acceleration_weight: 10.0 # c_rddot
  min_margin: 5.0           # N; Eq. (4.9) has 0 (see README: a few knots sit at 0 otherwise)
  eq49_grounds: [terrain]   # also re-plan these grounds with Eq. (4.9) as written (floor 0)
  height_smoothing_s: 1.0   # nominal CoM height profile: mean sole height, smoothed (s)
  zmp_weight: 1.0
  zmp_acceleration_weight: 1.0e-3
  zmp_height_weight: 100.0
  Q_w: null                 # identity, chapter 4
  solver: CLARABEL

# cam_sweep (the CoM box x CAM weight re-plans of the CAM explanation): set per profile

hydra:
  run:
    dir: outputs/walking/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/walking/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
