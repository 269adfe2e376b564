# @package _global_
# The base of one torque-output study row (python -m studies.study ROOT --suite torque):
# gait=trot under soft constraints (a gait row with a measurable match and the simplest footfall),
# the paper's torque output (control=torque) with no prior, seeds 0 and 1 side by side on 2 cores,
# at the torque study budget (train=torque_study). Every row adds its own overrides; the prior's
# schedule is pinned here so each prior row fades the same way and ends 100 iterations before training.
defaults:
  - override /train: torque_study
  - override /gait: trot
  - override /env: flat
  - override /control: torque
  - override /reward: tuned
  - override /ppo: paper
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1
  command:
    resample_s: []     # commands constant within an episode, as when the study ran
# control=torque as it was when the study was set up: no prior, no limit curriculum, no
# feed-forward, 20 N m per unit action; pinned so the rows keep their meaning if the defaults change
control:
  action_scale: 20.0
  action_clip: 4.0
  feedforward: none
  prior:
    kp: 0.0
    kd: 0.0
    schedule: exponential
    half_life_iterations: 50.0
    end_iteration: 250
  torque_limit:
    start_fraction: 1.0
    end_iteration: 100
analysis_report: false

hydra:
  sweeper:
    params:
      seed: 0,1
