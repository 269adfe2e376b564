# Local parallel jobs through the joblib launcher (hydra-joblib-launcher). With the default automatic
# thread counts (torch_threads=0, env.nthread=0) each job takes its share of the cores, CPUs / n_jobs
# (on 2 cores: 2 jobs x 1 thread), so they never oversubscribe them:
#   python -m gait_sweep -m hydra/launcher=parallel gait=trot,pace
defaults:
  - joblib

n_jobs: 2
backend: loky
