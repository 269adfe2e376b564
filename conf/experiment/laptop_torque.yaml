# @package _global_
# The paper's grid in its own action space: experiment=laptop's 36 jobs (6 gait rows x soft/hard x seeds
# 0, 1, 2, two 1-thread jobs side by side, resumable over sittings) with control=torque at the default
# budget (train=default, 650 iterations: the fading prior needs its 300 and the pure-torque rest).
#   python -m gait_sweep -m +experiment=laptop_torque
defaults:
  - laptop
  - override /control: torque
  - override /train: default
