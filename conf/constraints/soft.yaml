# Soft constraints (Section 3.4, footnote 1): only the aborts that end a fall.
name: soft
aborts: [wrong_contact, height]
height_below: 0.2
height_above: 0.1
