# @package _global_
# The paper's grid at laptop scale: the rows, constraint sets and seeds of experiment=paper (6 gait rows
# x soft/hard x seeds 0, 1, 2: 36 jobs) at the grid budget of the chosen action space (train=grid_pd,
# 350 iterations; train=grid_torque, 650), two 1-thread jobs side by side (joblib), the way a 2-core
# machine runs fastest. Re-running the command skips finished jobs and resumes
# interrupted ones, so the grid may be run over several sittings.
#   python -m gait_sweep -m +experiment=laptop                   # PD targets
#   python -m gait_sweep -m +experiment=laptop control=torque    # the paper's torque output
defaults:
  - paper
  - override /train: grid_${control}
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1
