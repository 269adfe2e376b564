# @package _global_
# The paper: the policy outputs the 12 joint torques, scaled, clipped at the 80 N m peak. Global
# package: the torque recipe also sets a training-command field (env.command.resample_s, below).
defaults:
  # torque output trains with a sharper tracking kernel (conf/reward/tuned_torque.yaml); Hydra only
  # lets a group override a group listed before it in conf/config.yaml, hence reward's place there
  - override /reward@_global_.reward: tuned_torque
  - _self_

control:
  mode: torque
  action_scale: 20.0     # N m per unit action
  action_clip: 4.0       # |a| <= 4, so |tau| <= 80 N m
  feedforward: none      # stance: add the stance-holding torques to the output
  # Fading PD prior (DecAP): tau += beta(it) [kp (q_stance - q) - kd qdot] during training only; beta is
  # exactly 0 from end_iteration on (must be below train.max_iterations), so the last 350 of the default
  # 650 iterations, checkpoint selection and evaluation are pure torque: the
  # paper's action space.
  # kp = kd = 0: off.
  prior:
    kp: ${control.kp}    # the gains of control=pd's PD law
    kd: ${control.kd}
    schedule: exponential
    half_life_iterations: 50.0
    end_iteration: 300
  # Torque-limit curriculum (SATA): the limit grows linearly from start_fraction x 80 N m at iteration 0
  # to 80 N m at end_iteration (must be below train.max_iterations). start_fraction 1: off.
  torque_limit:
    start_fraction: 1.0
    end_iteration: 100
# The gait reference is tracked on a clock: the desired contact set follows a 0.3 s stride, an equal
# share per set, where the paper's free tracker leaves the timing to the policy; under torque output the
# free tracker formed neither the half bound nor the rotary gallop (docs/results/levers.md). A gait
# file's own mode or period_s wins (the gait group merges after this one).
gait:
  mode: clocked
  period_s: 0.3
# Torque policies train on commands that change within the episode (a new one every 3-7 s): without
# them every torque trot but one fell at 3 m/s within 0.7 s of a standstill
env:
  command:
    resample_s: [3.0, 7.0]
