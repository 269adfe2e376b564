# Flat ground, 100 Hz physics, a 50 Hz policy, MuJoCo's default contact and a Newton solver, forward
# commands 0-3 m/s: the schema's defaults (gait_sweep/config/environment.py, EnvConfig).
{}
