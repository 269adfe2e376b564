# Half bound, left lead, 3 beats: both hinds together, then the trailing fore (RF), then the leading
# fore (LF) (shared/gaits.md).
name: half_bound
sequence:
  - [LH, RH]
  - [RF]
  - [LF]
