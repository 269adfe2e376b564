# Pace, 2 beats: the lateral pairs alternate (Hildebrand's gait classification).
name: pace
sequence:
  - [LF, LH]
  - [RF, RH]
