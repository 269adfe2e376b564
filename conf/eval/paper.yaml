# Section 5: 10 s runs at commands {3,0,0}, {2,0,0}, {1,0,0}.
commands: [[3.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
duration_s: 10.0
num_envs: 1
# Footnote 3: the aborts of the final CoT measurements (eq. 16, 17, 18).
aborts:
  name: final
  aborts: [wrong_contact, height, yaw_60]
  height_below: 0.2
  height_above: 0.1
# Retrospective best-checkpoint selection (Section 5): gait_sweep/selection.py.
select:
  criterion: score
  gait_weight: true
  duration_s: 5.0
