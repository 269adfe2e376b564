# Section 5's protocol is the schema's defaults (gait_sweep.config.learning.EvalConfig): 10 s runs at
# commands {3,0,0}, {2,0,0}, {1,0,0}, one episode each; footnote 3's aborts of the final CoT
# measurements (eq. 16, 17, 18); retrospective best-checkpoint selection by score over 5 s runs
# (gait_sweep/run/selection.py). Other presets (speed_sweep) build on this one.
{}
