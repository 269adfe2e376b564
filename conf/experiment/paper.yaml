# @package _global_
# The paper's grid (Tables 2-3): 6 gait rows x soft/hard constraints, seeds as an axis, at the paper's
# budget (train=paper: 4096 envs x 25,000 iterations; a GPU box or a long night per job).
#   python -m gait_sweep -m +experiment=paper
# Any axis can be narrowed or added on the command line, e.g. a reward axis:
#   python -m gait_sweep -m +experiment=paper reward=paper,tuned seed=0
defaults:
  - override /train: paper

hydra:
  sweeper:
    params:
      gait: canter,half_bound,pace,rotary_gallop,trot,none
      constraints: soft,hard
      seed: 0,1,2
