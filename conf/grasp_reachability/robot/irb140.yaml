# ABB IRB140 (the thesis's arm) from the joint offsets and limits of Drake's irb_140.urdf
# (its frames have -y up, hence the base roll of -90 deg: joint 1 at z = 0.1095 m; joint 6's
# limits there read lower = upper = -6.981, taken as +-6.981). End-effector point: the flange
# (the thesis used the palm centre of a Robotiq hand, not modelled here).
name: irb140
urdf: null
joints:
  - {name: joint1, xyz: [0.0, -0.1095, 0.0], axis: [0.0, -1.0, 0.0], lower: -3.14159265359, upper: 3.14159265359}
  - {name: joint2, xyz: [0.07, -0.2425, 0.0], axis: [0.0, 0.0, 1.0], lower: -1.57079633, upper: 1.91986218}
  - {name: joint3, xyz: [0.0, -0.360, 0.0], axis: [0.0, 0.0, 1.0], lower: -4.01425728, upper: 0.87266463}
  - {name: joint4, xyz: [0.2185, 0.0, 0.0], axis: [1.0, 0.0, 0.0], lower: -3.4906585, upper: 3.4906585}
  - {name: joint5, xyz: [0.1615, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.0943951, upper: 2.0943951}
  - {name: joint6, xyz: [0.065, 0.0, 0.0], axis: [1.0, 0.0, 0.0], lower: -6.98131701, upper: 6.98131701}
base_xyz: [0.0, 0.0, 0.0]
base_rpy: [-1.5707963267949, 0.0, 0.0]
ee_frame: flange
ee_point: [0.0, 0.0, 0.0]
box:
  centre: [0.65, 0.0, 0.45]
  size: 0.6
