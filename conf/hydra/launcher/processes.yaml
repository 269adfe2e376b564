# Jobs as local processes managed by submitit (hydra-submitit-launcher): the code path SLURM takes.
# All jobs start at once; with automatic thread counts each takes CPUs / jobs threads.
defaults:
  - submitit_local

timeout_min: 240
cpus_per_task: 2
gpus_per_node: 0
tasks_per_node: 1
mem_gb: 8
nodes: 1
