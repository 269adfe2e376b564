# The per-gait grid's budget under torque output (experiment=laptop picks grid_<control>): the default
# budget, 650 iterations, since the fading prior of control=torque takes 300 and the pure-torque rest
# is where the policy is selected from.
defaults:
  - default
