# Rotary gallop, 4 beats going round the body: RH, LH, LF, RF (Hildebrand's gait classification).
name: rotary_gallop
sequence:
  - [RH]
  - [LH]
  - [LF]
  - [RF]
