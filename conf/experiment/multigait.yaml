# @package _global_
# The conditioned grid: one policy for all gaits per constraint mode and seed (6 jobs), beside the
# per-gait laptop grid (+experiment=laptop, 36 jobs); resumable like it.
#   python -m gait_sweep -m +experiment=multigait
defaults:
  - override /gait: all
  - override /train: multigait
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1

hydra:
  sweeper:
    params:
      constraints: soft,hard
      seed: 0,1,2
