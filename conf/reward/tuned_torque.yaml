# reward=tuned with a sharper velocity-tracking kernel (c_v2 -8 instead of -5): the default reward of
# control=torque, which picks it in its defaults list (a reward= on the command line still wins).
# Under -5 a torque policy buys lower torque with a slower walk (0.86-0.89 m/s at a 1 m/s command).
defaults:
  - tuned
  - _self_
name: tuned_torque
constants:
  c_v2: -8.0
