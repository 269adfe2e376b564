# Laptop budget, a walking policy on a 2-core CPU: the schema's defaults (gait_sweep/config/learning.py,
# TrainConfig: 1024 envs x 24 steps x 650 iterations, a checkpoint every 50).
{}
