# Bound, 2 beats, asymmetrical: the front pair together, then the hind pair (Hildebrand's gait
# classification). Not in conf/gait, so no grid row trains it: the held-out gait of the one-policy-for-all-gaits
# comparison (docs/results/multigait.md): gait-sweep evaluate RUN_DIR gait=bound --config-dir examples
name: bound
sequence:
  - [LH, RH]
  - [LF, RF]
