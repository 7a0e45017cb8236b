# Feet on flat ground, hands on a table top z = 0.7, x in [0.15, 0.85], y in [0.2, 1.05]
# (pybullet: a 4 cm slab, legs left out); the hand's contact point stays 5 cm inside the edges
# (admissible region x in [0.2, 0.8], y in [0.25, 1.0]) so that all fingertips are on the top.
name: table
ground_mu: 1.0
hand:
  lower: [0.15, 0.2, 0.7]
  upper: [0.85, 1.05, 0.7]
  normal: [0.0, 0.0, 1.0]
  target: [0.3, 0.45, 0.7]   # initial hand contact point
  mu: 0.5
  thickness: 0.04
  edge_margin: 0.05
