# @package _global_
# The base of one row of the torque recipe study (python -m studies.study ROOT --suite torque_levers):
# gait=trot under soft constraints with control=torque as it stood when the study began (the
# fading PD prior, reward=tuned_torque) at the default budget (train=default, 650 iterations), seeds
# 0, 1 and 2. The recipe is pinned here, so the rows keep their meaning if the defaults take a winner.
defaults:
  - override /train: default
  - override /gait: trot
  - override /env: flat
  - override /control: torque
  - override /reward: tuned_torque
  - override /ppo: paper
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1
  command:
    resample_s: []
    curriculum:
      enabled: false
control:
  action_scale: 20.0
  action_clip: 4.0
  feedforward: none
  prior:
    kp: 80.0
    kd: 2.0
    schedule: exponential
    half_life_iterations: 50.0
    end_iteration: 300
  torque_limit:
    start_fraction: 1.0
    end_iteration: 100
analysis_report: false

hydra:
  sweeper:
    params:
      seed: 0,1,2
