# Canter, left lead, 3 beats: RH, then LH and RF together, then LF, the leading fore (shared/gaits.md).
name: canter
sequence:
  - [RH]
  - [LH, RF]
  - [LF]
