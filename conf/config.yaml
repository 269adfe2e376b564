# One run = robot + env + control + reward + constraints + gait + ppo + train budget + eval protocol.
# Every group's schema is in gait_sweep/config/; `python -m gait_sweep --cfg job` prints the result.
defaults:
  - gait_sweep_schema
  - robot: anymal_c
  - env: flat
  - reward: tuned   # before control: control=torque overrides it (conf/control/torque.yaml)
  - control: pd
  - constraints: soft
  - gait: none
  - ppo: paper
  - train: default
  - eval: paper
  - _self_

seed: 0
device: cpu            # network device: cpu | cuda (physics always runs on the CPU in MuJoCo)
torch_threads: 0       # 0: this job's share of the CPUs (CPUs / parallel jobs); collection and learning
                       # alternate, so torch and the rollout pool share it
evaluate_after_training: true
analysis_report: true  # a multirun ends with `python -m analysis SWEEP_DIR` (tables, figures, report)

hydra:
  help:  # `gait-sweep train --help`: the training command's config groups (the tool's commands: gait-sweep --help)
    app_name: gait-sweep
    template: |-
      gait-sweep train [overrides] (or python -m gait_sweep [overrides]): train a gait with PPO, select a
      checkpoint, evaluate its Cost of Transport, export its policy. One run: `gait-sweep gait=trot`; a grid:
      `gait-sweep -m +experiment=laptop [control=torque]`. The tool's other commands: `gait-sweep --help`.

      == Configuration groups (choose one with GROUP=OPTION) ==
      $APP_CONFIG_GROUPS
      == Config ==
      Override any field, e.g. `train.max_iterations=100 gait.max_state_s=0.4`; print the composed config
      with `--cfg job`; Hydra's own options: `--hydra-help`.
  callbacks:
    validate:  # every job of a multirun is checked before the first starts
      _target_: gait_sweep.run.sweepcheck.ValidateSweep
    report:
      _target_: analysis.callback.ReportCallback
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: runs/multirun  # jobs land in runs/multirun/<their overrides>: the same grid, the same dirs
    subdir: ${hydra.job.override_dirname}
  # gait_sweep writes RUN_DIR/.hydra itself, after claiming the directory (gait_sweep.run.job.write_hydra_record)
  output_subdir: null
  job_logging:
    handlers:
      file:  # opened at the first log record, not before the claim: a refused run or a read-only
        delay: true  # directory gets no empty __main__.log, and the real error is reported
  job:
    chdir: false
    config:
      override_dirname:  # a multirun job's directory: its overrides, e.g. constraints=soft,gait=trot
        # ...less those that change how a job runs, not what it computes: a sweep re-run with other
        # threads or another launcher finds (and skips or resumes) the same directories
        # (gait_sweep.run.job leaves the same keys out of the config hash)
        exclude_keys: [experiment, analysis_report, evaluate_after_training, torch_threads, env.nthread, gait.label,
                       eval.min_speed_fraction, train.extend_from]
