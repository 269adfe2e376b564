# A SLURM cluster through submitit (hydra-submitit-launcher); one array task per job. Set the
# partition (and account/qos if your cluster wants them) on the command line or in a copy of this file:
#   python -m gait_sweep -m +experiment=paper hydra/launcher=slurm hydra.launcher.partition=gpu \
#       device=cuda env.nthread=8 torch_threads=8 train=paper
defaults:
  - submitit_slurm

partition: ???
timeout_min: 720          # the paper's 25,000 iterations on one GPU with 8-16 CPU threads for MuJoCo
cpus_per_task: 16
gpus_per_node: 1
tasks_per_node: 1
mem_gb: 32
nodes: 1
array_parallelism: 36     # the paper's grid with 3 seeds is 36 jobs
