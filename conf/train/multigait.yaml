# One policy for all gaits (gait=all): twice a train=grid job's budget, so the 6 trainings of the
# conditioned grid cost a third of the 36 per-gait trainings (docs/multigait.md).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 700
save_interval: 50
