"""Inverse kinematics as BMIs (thesis Sec. 5.2.2, 5.3.5; App. A.3)."""
