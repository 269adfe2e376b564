# Joint position targets around the stance, tracked by a PD law at the physics rate; the gains are
# the schema's (ControlConfig.kp, kd: 80 N m / rad, 2 N m s / rad).
mode: pd
action_scale: 0.5      # rad per unit action
action_clip: 10.0
