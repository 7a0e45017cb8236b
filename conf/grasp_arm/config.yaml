# Section 5.3.5: arm + hand grasp optimization on a cylinder (Fig. 5-21 to 5-23).
# Schema and range checks: experiments/grasp_arm.py (ArmGraspConfig); alternation is
# cwslib.grasp_arm.alternation.ArmGraspSettings (its defaults and checks).
#   python -m experiments.grasp_arm                 # full profile: arm + hand move
#   python -m experiments.grasp_arm profile=quick   # arm fixed, hand only (tests)
defaults:
  - grasp_arm_schema
  - _self_
  - profile: full      # after _self_: a profile overrides the defaults below
  - override hydra/launcher: joblib   # the per-seed multirun (sweep/seeds.yaml)

out_dir: results/grasp_arm
seed: 0
move_arm: true         # the contact step moves the arm joints too (false: hand only)
robot:
  arm_urdf: ur_description/urdf/ur5_joint_limited_robot.urdf        # example-robot-data robots/
  hand_urdf: allegro_hand_description/urdf/allegro_right_hand.urdf
  flange: tool0
  mount_xyz: [0.0, 0.0, 0.095]   # the Allegro palm_link origin (finger bases) over the flange
  mount_rpy: [0.0, 0.0, 0.0]
  palm: palm_link
  tips: [link_15.0_tip, link_3.0_tip, link_7.0_tip]   # thumb, index, middle (the contacts)
  tip_point: [0.0, 0.0, 0.0]     # fingertip sphere centre in each tip frame
  tip_radius: 0.012              # the URDF's fingertip collision spheres
  arm_posture: [0.0, -1.2, 1.6, -0.4, 1.5708, 0.0]  # UR5 joints of the start (rad)
  finger_links:                  # per finger, for the finger-finger penetration report
    - [link_12.0, link_13.0, link_14.0, link_15.0, link_15.0_tip]
    - [link_0.0, link_1.0, link_2.0, link_3.0, link_3.0_tip]
    - [link_4.0, link_5.0, link_6.0, link_7.0, link_7.0_tip]
    - [link_8.0, link_9.0, link_10.0, link_11.0, link_11.0_tip]
object:                          # thesis code: r 0.04, half-height 0.1, mu 2, 4 edges
  radius: 0.04
  half_height: 0.1
  band: 0.09                     # contacts at |z| <= band (the fingertip sphere stays on the side)
  offset_in_palm: [0.08, -0.045, 0.05]  # cylinder centre from the palm at the start posture
  axis_in_palm: [0.0, 1.0, 0.0]  # cylinder axis (object z) across the palm
  mu: 2.0
  num_edges: 4
  Q_w_diag: [10.0, 10.0, 10.0, 500.0, 500.0, 500.0]
start:                           # the "tip" grasp (Fig. 5-21): fingertip targets, object frame
  angles_deg: [-20.0, 170.0, 170.0]   # about the axis from object +x (thumb opposite the fingers)
  heights_m: [0.06, 0.08, 0.05]
  target_weight: 0.3
  starts: 12
  seed: null           # of the multi-start least squares (null: the pipeline's seed)
alternation:                     # thesis code: res_tol 0.001 / 150 its in the contact step,
  max_iterations: 50             # alpha 0.05, up to 50 alternations
  bmi_tol: 1.0e-3
  bmi_iterations: 150
  alpha: 0.05
  restarts: 0
  stall_iterations: 10
  trust_radius: 0.3              # contacts, normalized frame (units of the half-height)
  min_trust_radius: 0.02
  joint_trust: 0.15              # half-angle trust region at trust_radius
  objective_weight: 2.0
  rtol: 1.0e-3
  time_limit_s: 900.0            # a guard only: no new iteration after this (the run converges;
                                 # the library default is null, no limit)
  collision_margin_m: 1.0e-3     # link spheres kept this far out of the cylinder
  collision_penalty: 0.0         # cuts in the BMI off (see docs/grasp_arm.md); push-out on
  push_out_evaluations: 100
collision:                       # link spheres (cwslib.robots.link_spheres) out of the cylinder
  enabled: true
  n_spheres: 4                   # per collision geometry
  exclude: []                    # empty: the contact fingertip spheres (<tip>_0)
  tip_exclusion_m: 0.01          # balls on a contact tip's link this close to its centre
hold:                            # pybullet hold test (cwslib.grasp_arm.hold.HoldSettings)
  mass_kg: 0.2
  grip_force_n: 4.0              # smallest planned normal force per fingertip
  ramp_rate: 20.0                # disturbance growth (Q_w norm per second), 12 directions
  slip_m: 5.0e-3
  slip_deg: 5.0
penetration_depth_m: 1.0e-3      # overlaps reported beyond this depth

seeds:                 # per-seed runs (issue 20): python -m experiments.grasp_arm --multirun
  enabled: true        #   +sweep=seeds out_dir=results/grasp_arm_seeds (dvc stage grasp_arm_seeds)
  points_dir: results/grasp_arm_seeds
  job: false

hydra:
  run:
    dir: outputs/grasp_arm/${now:%Y-%m-%d_%H-%M-%S}
