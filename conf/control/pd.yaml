# Joint position targets around the stance, tracked by a PD law at the physics rate.
mode: pd
action_scale: 0.5      # rad per unit action
kp: 80.0               # N m / rad
kd: 2.0                # N m s / rad
action_clip: 10.0
