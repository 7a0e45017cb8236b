# @package _global_
# The whole arm + hand moves in the contact step.
move_arm: true
