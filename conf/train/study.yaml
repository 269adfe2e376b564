# The learning-quality study's budget (studies/study.py, docs/study.md): 1024 envs x 24 steps x 200
# iterations = 4.9M samples; two seeds side by side at 1 thread each take about 8 minutes on 2 cores.
num_envs: 1024
num_steps_per_env: 24
max_iterations: 200
save_interval: 50
