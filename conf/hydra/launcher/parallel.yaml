# Local parallel jobs through the joblib launcher (hydra-joblib-launcher). Give each job its share of
# the cores, or they oversubscribe them: on 2 cores, 2 jobs x 1 thread:
#   python -m gait_sweep -m hydra/launcher=parallel env.nthread=1 torch_threads=1 gait=trot,pace
defaults:
  - joblib

n_jobs: 2
backend: loky
