# Pace, 2 beats: the lateral pairs alternate (Hildebrand's gait classification; docs/gaits.md).
name: pace
sequence:
  - [LF, LH]
  - [RF, RH]
