# @package _global_
# Small sizes for tests: same code path, a short walk on each ground.
flat:
  num_steps: 3
  schedule:
    dt: 0.1
    initial_double: 1.0
    single: 0.8
    double: 0.4
    final_double: 1.0
terrain:
  rows_x: [0.4, 0.8]
  heights: [[0.2, 0.2], [0.2, 0.35]]
cam_sweep:
  half_sizes_xy: [0.1, 0.3]
  cam_weights: [30.0]
