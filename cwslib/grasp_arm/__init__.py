"""UR5 + Allegro arm-and-hand grasp optimization (thesis Sec. 5.3.5, Fig. 5-21 to 5-23)."""
