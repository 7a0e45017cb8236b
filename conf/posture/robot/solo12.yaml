# Solo-12, the Little Dog stand-in of Sec. 5.4.2. The foot collision mesh (solo_foot.stl) is
# a 16 mm sphere cut by the planes y = +-8.25 mm of the foot frame: the contact point is
# centre - 0.017 n (16 mm hull + 1 mm pybullet collision margin) while the surface normal stays within 60 degrees of the foot's x-z plane
# (|n . y_foot| <= 0.5); measured in tests/test_push.py.
name: solo12
urdf: solo12
mass_range: [2.4, 2.6]
joints:               # the SRDF "standing" legs (regular expressions on joint names)
  "[FH]L_HAA": 0.1
  "[FH]R_HAA": -0.1
  "F._HFE": 0.8
  "H._HFE": -0.8
  "F._KFE": -1.6
  "H._KFE": 1.6
joint_limits:         # tighter than the URDF's +-10 rad; knees bent as in the SRDF
  ".*_HAA": [-0.8, 0.8]
  ".*_HFE": [-2.0, 2.0]
  "F._KFE": [-2.9, -0.2]
  "H._KFE": [0.2, 2.9]
# keep_out: the shank (hull half-width 13.5 mm along the foot frame's z axis up to the knee at
# 0.16 m) stays 18 mm off the contact plane, the knee 25 mm.
contacts:
  FL: {frame: FL_FOOT, radius: 0.017, side_axis: [0.0, 1.0, 0.0], max_side_cos: 0.5, nominal_xy: [0.21, 0.16],
       keep_out: &shank [[0.0, 0.0, 0.04, 0.018], [0.0, 0.0, 0.09, 0.018], [0.0, -0.008, 0.16, 0.025]]}
  FR: {frame: FR_FOOT, radius: 0.017, side_axis: [0.0, 1.0, 0.0], max_side_cos: 0.5, nominal_xy: [0.21, -0.16],
       keep_out: *shank}
  HL: {frame: HL_FOOT, radius: 0.017, side_axis: [0.0, 1.0, 0.0], max_side_cos: 0.5, nominal_xy: [-0.21, 0.16],
       keep_out: *shank}
  HR: {frame: HR_FOOT, radius: 0.017, side_axis: [0.0, 1.0, 0.0], max_side_cos: 0.5, nominal_xy: [-0.21, -0.16],
       keep_out: *shank}
clearance:
  base_link: 0.12
  FL_LOWER_LEG: 0.02
  FR_LOWER_LEG: 0.02
  HL_LOWER_LEG: 0.02
  HR_LOWER_LEG: 0.02
