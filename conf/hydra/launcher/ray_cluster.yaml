# A Ray cluster through hydra-ray-launcher (pip install -e ".[ray]"); start or join the cluster first
# (`ray start --head`, or address=auto on a node of a running cluster):
#   python -m gait_sweep -m +experiment=paper hydra/launcher=ray_cluster device=cuda train=paper
defaults:
  - ray

ray:
  init:
    address: auto
  remote:
    num_cpus: 8
    num_gpus: 1
