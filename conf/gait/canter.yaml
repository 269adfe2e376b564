# Canter, left lead, 3 beats: RH, then LH and RF together, then LF, the leading fore (Hildebrand's gait classification; docs/gaits.md).
name: canter
sequence:
  - [RH]
  - [LH, RF]
  - [LF]
