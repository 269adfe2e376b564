# Hard constraints (Section 3.4, footnote 2): soft's rewards plus tighter aborts that cut the search
# space: wrong contact (eq. 16), height (eq. 17), yaw beyond 40 deg (eq. 19) and the straight-line
# corridor, x < -0.3 m or |y| > 0.1 m from the start (eq. 20).
name: hard
aborts: [wrong_contact, height, yaw_40, corridor]
height_below: 0.2
height_above: 0.1
corridor_x_min: -0.3
corridor_y_max: 0.1
