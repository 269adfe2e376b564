# @package _global_
# A few seconds: for tests and for checking a config end to end. Its evaluation is a check, not a
# measurement: one episode per command at the training's physics step.
train:
  num_envs: 16
  num_steps_per_env: 8
  max_iterations: 2
  save_interval: 1
eval:
  num_envs: 1
  physics_timestep: null
