# The per-gait grid's budget under PD targets (experiment=laptop picks grid_<control>): train=grid.
defaults:
  - grid
