"""The simulation: the MuJoCo model of the robot, its physics step, actuation, the observation terms, the
velocity commands and the reference gaits' trackers, batched over all envs (env.py puts them together as
rsl-rl's VecEnv).
"""
