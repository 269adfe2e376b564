# Pace, 2 beats: the lateral pairs alternate (shared/gaits.md).
name: pace
sequence:
  - [LF, LH]
  - [RF, RH]
