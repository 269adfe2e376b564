# The paper's scale: 25,000 iterations ("epochs") of 4096 envs; for a GPU box or a long night.
num_envs: 4096
max_iterations: 25000
save_interval: 500
