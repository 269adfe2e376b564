# The speed sweep: CoT against forward speed, 0.25 to 3.0 m/s in steps of 0.25, 3 episodes per
# speed from different randomised starts, 10 s each, under the paper's final aborts (footnote 3). Run on
# a finished run or sweep without retraining; results go to eval_speed_sweep.json / .mcap beside eval.json:
#   gait-sweep evaluate RUN_OR_SWEEP_DIR eval=speed_sweep
defaults:
  - paper
  - _self_

speeds: [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
num_envs: 3
