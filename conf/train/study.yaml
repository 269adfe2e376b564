# The learning-quality study's budget (studies/study.py, docs/study.md): 1024 envs x 24 steps x 200
# iterations = 4.9M samples (its wall times: docs/study.md).
num_envs: 1024
num_steps_per_env: 24
max_iterations: 200
save_interval: 50
