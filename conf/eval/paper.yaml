# Section 5: 10 s runs at commands {3,0,0}, {2,0,0}, {1,0,0}.
commands: [[3.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
duration_s: 10.0
num_envs: 1
