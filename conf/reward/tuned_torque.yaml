# reward=tuned with a sharper velocity-tracking kernel (c_v2 -8 instead of -5): the default reward of
# control=torque, which picks it in its defaults list (a reward= on the command line still wins).
# Why -8, and what it costs: docs/results/torque.md.
defaults:
  - tuned
  - _self_
name: tuned_torque
constants:
  c_v2: -8.0
