# Laptop budget: a walking policy on a 2-core CPU (its measured wall times: docs/results.md).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 650
save_interval: 50
