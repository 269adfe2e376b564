# @package _global_
# The paper's grid at laptop scale: 6 gait rows x soft/hard, one seed, train=grid budget
# (about 9 minutes per job on 2 cores; docs/gaits.md).
#   python -m gait_sweep -m +experiment=laptop
defaults:
  - override /train: grid

hydra:
  sweeper:
    params:
      gait: canter,half_bound,pace,rotary_gallop,trot,none
      constraints: soft,hard
