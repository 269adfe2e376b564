# reward=tuned with a sharper velocity-tracking kernel (c_v2 -8 instead of -5) and the gait-error factor: the
# default reward of control=torque, which picks it in its defaults list (a reward= on the command line still wins).
# Under -5 a torque policy buys lower torque with a slower walk (0.86-0.89 m/s at a 1 m/s command).
# A gait error scales every reward term down (exp(-e / 0.25), e the share of feet off the desired set,
# its overlap with the next or the flight toward it) rather than competing with them: without it the
# torque policy settles on a trot or canter before r_gg's gate opens (docs/results/levers.md).
defaults:
  - tuned
  - _self_
name: tuned_torque
constants:
  c_v2: -8.0
  gait_error_sigma: 0.25
  gait_error_form: transition
