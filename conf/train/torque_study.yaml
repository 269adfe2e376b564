# The torque study's budget (studies/study.py --suite torque, docs/torque.md): 1024 envs x 24 steps x
# 350 iterations = 8.6M samples (the train=grid budget), so a prior fading out by iteration 250 leaves
# 100 iterations of pure torque (its wall times: docs/torque.md).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 350
save_interval: 50
