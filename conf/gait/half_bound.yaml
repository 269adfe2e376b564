# Half bound, left lead, 3 beats: both hinds together, then the trailing fore (RF), then the leading
# fore (LF) (Hildebrand's gait classification).
name: half_bound
sequence:
  - [LH, RH]
  - [RF]
  - [LF]
