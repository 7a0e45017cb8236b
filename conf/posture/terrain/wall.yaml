# Feet on flat ground, hands on the wall y = 0.6 (normal -y), x in [-0.35, 0.65],
# z in [0.55, 1.45] (pybullet: a 4 cm slab); admissible region 5 cm inside the edges.
name: wall
ground_mu: 1.0
hand:
  lower: [-0.35, 0.6, 0.55]
  upper: [0.65, 0.6, 1.45]
  normal: [0.0, -1.0, 0.0]
  target: [0.1, 0.6, 0.85]
  mu: 0.5
  thickness: 0.04
  edge_margin: 0.05
