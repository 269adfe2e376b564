# The learning-quality study's budget (studies/study.py): 1024 envs x 24 steps x 200
# iterations = 4.9M samples.
max_iterations: 200
