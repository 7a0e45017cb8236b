# Feet on flat ground, each in its own quadrant (>= 5 cm from the body axes). Initial stance:
# feet pulled in to 57 % x 44 % of their nominal positions, CoM 4.5 cm to the left (poor).
name: flat
ground_mu: 0.8
foot_region: 0.05
reach: 0.6
stance_scale: [0.57, 0.44]
com_offset: [0.0, 0.045]
