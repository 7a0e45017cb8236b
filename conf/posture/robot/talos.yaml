# TALOS (talos_reduced.urdf), the Atlas stand-in of Sec. 5.4.2: soles flat on the ground,
# left hand touching a table or wall with its fingertips. Contact geometry from the pybullet
# collision shapes: the ankle's convex hull covers x in [-0.11, 0.098], y in +-0.062 under the
# sole frame but its bottom is 3 mm out of plane (a "flat" foot rests on one vertex), so in
# pybullet the ankle collides as the sole box below (sim_boxes; corners = the model's sole
# corners); the gripper's three fingertips end 0.1536 m below gripper_left_base_link along its
# -z axis (hull vertex at 0.1516 plus the 2 mm pybullet measured at rest).
name: talos
urdf: talos
srdf: talos_data/srdf/talos.srdf
reference: half_sitting
mass_range: [85.0, 95.0]
contacts:
  left_foot:
    frame: left_sole_link
    points: [[0.095, 0.06, 0.0], [0.095, -0.06, 0.0], [-0.105, 0.06, 0.0], [-0.105, -0.06, 0.0]]
    align: true
  right_foot:
    frame: right_sole_link
    points: [[0.095, 0.06, 0.0], [0.095, -0.06, 0.0], [-0.105, 0.06, 0.0], [-0.105, -0.06, 0.0]]
    align: true
  left_hand:
    frame: gripper_left_base_link
    role: hand
    points: [[0.0, 0.0, -0.1536]]
    align: true          # frame z along the surface normal: fingertips pressing on it
    max_force: 200.0     # N, the hand's bounded force polytope (thesis)
clearance:
  gripper_right_base_link: 0.2
  leg_left_4_link: 0.2
  leg_right_4_link: 0.2
upright:
  base_link: 20.0
  torso_2_link: 30.0
min_distance:
  - [left_sole_link, right_sole_link, 0.2]
sim_boxes:              # pybullet collision of the ankles: the sole box 20 x 12 x 1 cm
  leg_left_6_link: {size: [0.2, 0.12, 0.01], xyz: [-0.005, 0.0, -0.102]}
  leg_right_6_link: {size: [0.2, 0.12, 0.01], xyz: [-0.005, 0.0, -0.102]}
