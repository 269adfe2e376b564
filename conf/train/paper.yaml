# The paper's scale: 25,000 iterations ("epochs"); for a GPU box or a long night.
num_envs: 4096
num_steps_per_env: 24
max_iterations: 25000
save_interval: 500
