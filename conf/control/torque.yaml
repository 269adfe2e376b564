# The paper: the policy outputs the 12 joint torques, scaled, clipped at the 80 N m peak.
mode: torque
action_scale: 20.0     # N m per unit action
action_clip: 4.0       # |a| <= 4, so |tau| <= 80 N m
feedforward: none      # stance: add the stance-holding torques to the output (docs/results.md)
