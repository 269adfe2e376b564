# Canter, left lead, 3 beats: RH, then LH and RF together, then LF, the leading fore (Hildebrand's gait classification).
name: canter
sequence:
  - [RH]
  - [LH, RF]
  - [LF]
