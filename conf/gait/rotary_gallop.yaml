# Rotary gallop, 4 beats going round the body: RH, LH, LF, RF (shared/gaits.md).
name: rotary_gallop
sequence:
  - [RH]
  - [LH]
  - [LF]
  - [RF]
