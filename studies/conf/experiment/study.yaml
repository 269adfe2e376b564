# @package _global_
# The base of one learning-quality study row (studies/study.py adds the row's own overrides):
# gait=pace under soft constraints (the row whose gait match varied most, 0.14-0.67), seeds 0 and 1
# side by side on 2 cores, at the study budget (train=study). The recipe the levers were measured
# against (the defaults before the study) is pinned here, so the study means the same after the
# defaults took its winners.
#   python -m studies.study runs/study            # every row, then docs-ready tables
defaults:
  - override /train: study
  - override /gait: pace
  - override /env: flat
  - override /reward: tuned
  - override /ppo: paper
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1
  observe_heading: false
reward:
  scale: 1.0
  weights:
    gait: 2.0
  constants:
    gait_gate: none
analysis_report: false

hydra:
  sweeper:
    params:
      seed: 0,1
