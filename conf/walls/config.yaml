# Section 5.5: whole-body trajectory between two walls maximizing the CWS margin (Fig. 5-27,
# 5-28). Schema: experiments/walls.py (WallsConfig), derived from the library's settings
# (cwslib.walls: WallsRobot, WallsContact, WallsGeometry, SolverOptions, Weights), which hold
# the defaults and range checks. The robot comes from the group conf/walls/robot (any URDF: python -m experiments.walls robot=<name>), the knots and
# contact sequence from the profile (full: the thesis code's 12 knots; quick: 5 knots, fixed
# multipliers). Scene values scale the thesis code's (Atlas, 175 kg: walls at y = +-0.85 m,
# 2 m long about x = 0.5, 2 m high; hands at z >= 0.8) to the robot.
defaults:
  - walls_schema
  - robot: talos
  - _self_
  - profile: full        # after _self_: a profile overrides the values below

out_dir: results/walls
Q_w: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # thesis: Q_w = I
scene:
  inner_y: null          # null: the hands' lateral reach in robot.reach_joints less reach_margin
  reach_margin: 0.05
  thickness: 0.1
  x: [-0.5, 1.5]
  height: 2.0
  hand_z: [0.7, 1.5]
  gap_x: null            # e.g. [0.2, 0.35]: the thesis code's "trap" (a hole in the floor)
  gap_y: null
weights:                 # Eq. 5.57; margin = c_eps per unit of eps / (m g)
  com_acc: 1.0e-2
  joint_velocity: 1.0e-3
  posture: 1.0e-2
  cam: 1.0e-3
  margin: 1.0
  forces: 1.0e-4
nlp:
  dt: [0.2, 0.3]         # thesis code
  duration: [2.5, 4.0]   # thesis code
  backoff: 0.9           # thesis code: multipliers at 0.9 of the best eps
  linear_solver: mumps   # the HSL solvers are not installed
  max_cpu_time: 1200.0   # per NLP (library default 600 s); max_iter: the profiles
verify:
  replay_samples: 4      # pybullet replay (depth = shortest way out of a wall)
  clearance:             # depth past the faces that look at the robot (clearance_<phase>.csv)
    samples: 20          # per interval, q[i] (+) s v[i+1] dt[i+1]
    contact_radius: 0.01 # vertices this close to an active contact point: not against its surface
  library_sdp: false
collision:               # beyond the thesis: every link off the walls and the floor (phase 3)
  enabled: true
  initial: false         # phase 1 (the thesis's unoptimized motion) without
  n_spheres: 6           # per collision geometry (cwslib.robots.link_spheres)
  samples: 3             # per interval, s = 1/4, 1/2, 3/4
  screen: 0.3            # sphere-face pairs within 0.3 m at a phase-1 knot get rows
  margin: 0.0
  tip_depth: 0.02        # fingertip vertices held off the wall at a hand's stance knots
dynamic_replay:          # pybullet, torque control tracking the optimized motion
  enabled: true
  time_step: 5.0e-4
  kp: 1600.0             # joint-space PD on the acceleration (1/s^2), free flyer included
  kd: 80.0
  hold: 0.5              # s at the final posture after the last knot
  effort_limits: true    # torques clipped at the URDF's effort limits

hydra:
  run:
    dir: outputs/walls/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/walls/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
