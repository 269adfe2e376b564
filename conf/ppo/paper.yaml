# Table 1 of the paper, plus rsl-rl's settings the paper does not print: the schema's defaults
# (gait_sweep/config/learning.py, PPOConfig), each with its meaning there.
{}
