# Trot, 2 beats: the diagonal pairs alternate (Hildebrand's gait classification). Written as its beats only; the
# in-between sets (all four feet down, or none in a running trot) earn no r_gg but do not stop the
# tracker.
name: trot
sequence:
  - [LF, RH]
  - [RF, LH]
