# TALOS (talos_reduced.urdf, free-flyer, 90.3 kg), the Atlas stand-in. Feet: the thesis code
# uses one point per sole centre and two outer-edge points per foot at the last knots; here
# the two outer-edge points of each sole (the sole is x in [-0.105, 0.095], y in +-0.06 of
# the sole frame) at every knot, so that double support without hands has a margin. Hands:
# the gripper fingertips (0.1536 m along -z of gripper_*_base_link) pressing on the walls,
# 400 N bound (thesis code), fingers within 26 degrees of the wall normal, 10 cm off the wall in
# the air.
name: talos
urdf: talos
srdf: talos_data/srdf/talos.srdf
reference: half_sitting
mass_range: [85.0, 95.0]
joints:                       # nominal posture: arms out to the walls, elbows bent
  arm_left_2_joint: 1.0
  arm_right_2_joint: -1.0
  arm_left_4_joint: -1.2
  arm_right_4_joint: -1.2
reach_joints: {}              # the walls' distance: hands' reach in the nominal posture
locked: ["gripper_.*", "head_.*"]
knees: "leg_.*_4_joint"
knee_min: 0.3                 # thesis code (Atlas): 0.5, 0.8 at knot 1
knee_min_first: 0.5
hands: [left_hand, right_hand]
contacts:
  left_foot:
    frame: left_sole_link
    surface: ground
    points: [[0.095, 0.06, 0.0], [-0.105, 0.06, 0.0]]
    mu: 2.0                   # thesis code: ground mu 2, 4 edges
    num_edges: 4
    flat: true
    bodies: leg_left_6_link   # the sole's link: its spheres may touch the ground in a stance
  right_foot:
    frame: right_sole_link
    surface: ground
    points: [[0.095, -0.06, 0.0], [-0.105, -0.06, 0.0]]
    mu: 2.0
    num_edges: 4
    flat: true
    bodies: leg_right_6_link
  left_hand:
    frame: gripper_left_base_link
    surface: left_wall
    points: [[0.0, 0.0, -0.1536]]
    mu: 1.0                   # thesis code: walls mu 1, 3 edges, 400 N
    num_edges: 3
    max_force: 400.0
    approach: [0.0, 0.0, -1.0]
    approach_cos: 0.9
    swing_clearance: 0.1
    bodies: gripper_left_.*   # the gripper's links: in a stance only the fingertips' vertices stay off the wall
  right_hand:
    frame: gripper_right_base_link
    surface: right_wall
    points: [[0.0, 0.0, -0.1536]]
    mu: 1.0
    num_edges: 3
    max_force: 400.0
    approach: [0.0, 0.0, -1.0]
    approach_cos: 0.9
    swing_clearance: 0.1
    bodies: gripper_right_.*
wall_clearance:               # elbows stay 10 cm inside the walls
  arm_left_4_link: 0.1
  arm_right_4_link: 0.1
foot_separation: [left_sole_link, right_sole_link, 0.18]
upright:
  base_link: 20.0
  torso_2_link: 30.0
sim_boxes:                    # pybullet: the ankles collide as the sole box (see conf/posture)
  leg_left_6_link: [0.2, 0.12, 0.01, -0.005, 0.0, -0.102]
  leg_right_6_link: [0.2, 0.12, 0.01, -0.005, 0.0, -0.102]
