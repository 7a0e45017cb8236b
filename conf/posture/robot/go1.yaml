# Unitree Go1 (example-robot-data go1_description): spherical feet of 2 cm radius centred on
# the *_foot frames (21 mm with pybullet's 1 mm collision margin); nominal posture: the SRDF
# "standing" state. keep_out: the calf (a 16 mm box up the foot frame's z axis to the knee at
# 0.213 m) stays 15 mm off the contact plane.
name: go1
urdf: go1_description/urdf/go1.urdf
srdf: go1_description/srdf/go1.srdf
reference: standing
mass_range: [12.0, 14.5]
contacts:
  FL: {frame: FL_foot, radius: 0.021,
       keep_out: &calf [[0.0, 0.0, 0.05, 0.015], [0.0, 0.0, 0.12, 0.015], [0.0, 0.0, 0.2, 0.015]]}
  FR: {frame: FR_foot, radius: 0.021, keep_out: *calf}
  RL: {frame: RL_foot, radius: 0.021, keep_out: *calf}
  RR: {frame: RR_foot, radius: 0.021, keep_out: *calf}
clearance:
  trunk: 0.15
  FL_calf: 0.05
  FR_calf: 0.05
  RL_calf: 0.05
  RR_calf: 0.05
