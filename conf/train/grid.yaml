# A grid budget: half the default, for the 36-job grid on a 2-core CPU (measured times: docs/gaits.md).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 350
save_interval: 50
