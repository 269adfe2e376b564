# Soft constraints (Section 3.4, footnote 1): the gait is shaped by the rewards; only the aborts that
# end a fall or a turn-away fire: wrong contact (eq. 16), height (eq. 17), yaw beyond 60 deg (eq. 18).
name: soft
aborts: [wrong_contact, height, yaw_60]
height_below: 0.2
height_above: 0.1
