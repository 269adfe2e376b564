# A few seconds: for tests and for checking a config end to end.
num_envs: 16
num_steps_per_env: 8
max_iterations: 2
save_interval: 1
