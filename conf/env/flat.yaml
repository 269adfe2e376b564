# Flat ground, 100 Hz physics, 50 Hz policy (dt = 0.02 s, the paper's Delta t). 100 Hz passes the
# stand test and trains a walking policy; 200 Hz (timestep 0.005, decimation 4) costs 1.6x the
# training time on 2 cores (docs/results.md).
# Contact settings: see docs/contact.md (a 10 s stand must hold: tests/test_robot.py).
timestep: 0.01
decimation: 2
episode_length_s: 20.0
nthread: 0             # rollout threads; 0: this job's share of the CPUs (as torch_threads)
contact:
  solref: [0.02, 1.0]
  solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  cone: pyramidal
  impratio: 1.0
  condim: 3
  noslip_iterations: 2
solver:
  solver: newton
  iterations: 8
  ls_iterations: 8
command:               # sampled uniformly at each episode start (resample_s: also within it)
  vx: [0.0, 3.0]
  vy: [0.0, 0.0]
  yaw_rate: [0.0, 0.0]
init_joint_noise: 0.1
init_velocity_noise: 0.1
# sin, cos of the yaw since the episode's start in the observation: removes the yaw-drift aborts
# (docs/study.md)
observe_heading: true
