# @package _global_
# The base of one learning-quality study row (analysis/study.py adds the row's own overrides):
# gait=pace under soft constraints (the row whose gait match varied most, 0.14-0.67), seeds 0 and 1
# side by side on 2 cores, at the study budget (train=study).
#   python -m analysis.study runs/study            # every row, then docs-ready tables
defaults:
  - override /train: study
  - override /gait: pace
  - override /hydra/launcher: parallel

torch_threads: 1
env:
  nthread: 1
analysis_report: false

hydra:
  sweeper:
    params:
      seed: 0,1
