# A grid budget: 6 jobs in about an hour on a 2-core CPU (docs/gaits.md has the measured times).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 350
save_interval: 50
