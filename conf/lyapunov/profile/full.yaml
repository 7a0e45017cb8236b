# @package _global_
# The values of config.yaml (>= 1e6 falsification samples per mode, 200 + 200 runs).
