# UR5 of example-robot-data (joint-limited variant: every joint in [-pi, pi]), fixed base at
# the origin; end-effector point: the tool flange (frame tool0). Its outer reach boundary is
# close to a sphere of radius 0.95 m about the first joint's origin (0, 0, 0.089), so the
# cube below straddles it.
name: ur5
urdf: ur_description/urdf/ur5_joint_limited_robot.urdf
base_xyz: [0.0, 0.0, 0.0]
base_rpy: [0.0, 0.0, 0.0]
ee_frame: tool0
ee_point: [0.0, 0.0, 0.0]
box:
  centre: [0.75, 0.0, 0.3]
  size: 0.6
