# @package _global_
# Thesis scale (default): 397 knots on flat ground, 272 on the cinderblocks.
flat:
  num_steps: 14

# Why the flat normalized CAM is 0.085 (issue 22): the flat CWS plan (polytope region)
# re-planned per CoM box half size (x, y; z from planner.polytope_half_size) and CAM weight c_s, into
# tables/cam_sweep.csv and figures/cam_sweep.png ([] skips it). Neither value is in the thesis
# text; the field notes record no CoM box or CAM weight from the thesis code either.
cam_sweep:
  half_sizes_xy: [0.05, 0.1, 0.2, 0.3]
  cam_weights: [3.0, 30.0, 300.0]
