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
  help:  # `gait-sweep --help`: the training command's options, and every other command of the tool
    app_name: gait-sweep
    template: |-
      gait-sweep (python -m gait_sweep): train a gait with PPO, select a checkpoint, evaluate its Cost of
      Transport. One run: `gait-sweep gait=trot`; a grid: `gait-sweep -m +experiment=laptop [control=torque]`.

      == The other commands (each takes --help) ==
      python -m gait_sweep.evaluate RUN_OR_SWEEP [eval=speed_sweep] [gait=NAME]   evaluate again: another checkpoint, speed grid or gait
      python -m gait_sweep.selection RUN_DIR         re-score the checkpoints and choose one (selection.json)
      python -m gait_sweep.export RUN_DIR            the chosen policy as policy.onnx, policy.json, policy.xml
      python gait_sweep/replay.py POLICY.json        run an exported policy in plain MuJoCo (no training code)
      python -m gait_sweep.animate RUN_OR_POLICY OUT.mp4 [--speed V --duration S]   a video of a policy
      python -m gait_sweep.bench                     throughput: env and training against raw mujoco.rollout
      python -m gait_sweep.tb_summary RUN_OR_SWEEP   a finished run's config and metrics for TensorBoard's HParams
      python -m gait_sweep.foxglove_layout           the Foxglove layout for the MCAP logs
      python -m analysis SWEEP_DIR                   the report: Tables 2-3, figures, animations (md, html, json)
      python -m analysis REPORT/episodes.csv         the tables alone from a report's episodes
      python -m analysis.animation RUN/eval.mcap OUT.gif   one episode as a GIF
      python -m analysis.trainlog RUN --tags TAG --at N    a training metric at given iterations
      python -m analysis.policies PER_GAIT ONE_POLICY      one policy for all gaits against one per gait
      python -m analysis.action_space SWEEP ...      CoT under PD targets against torques
      python -m analysis.three_way PD TORQUE         Tables 2-3 three ways: the paper, torque output, PD targets
      python -m analysis.studycurves ...             training curves of study rows
      python -m studies.study ROOT --suite S [--seeds 0,1,2]   the learning-quality studies (run in a queue, tabulate)
      python -m studies.selection_check RUN_OR_SWEEP re-score every checkpoint at full length
      python -m studies.convergence POLICY ... --out DIR   CoT at finer physics steps and solver settings

      == Configuration groups (choose one with GROUP=OPTION) ==
      $APP_CONFIG_GROUPS
      == Config ==
      Override anything, e.g. `train.max_iterations=100 gait.max_state_s=0.4`; print it with --cfg job.

      $CONFIG
  callbacks:
    validate:  # every job of a multirun is checked before the first starts
      _target_: gait_sweep.sweepcheck.ValidateSweep
    report:
      _target_: analysis.callback.ReportCallback
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: runs/multirun  # jobs land in runs/multirun/<their overrides>: the same grid, the same dirs
    subdir: ${hydra.job.override_dirname}
  # gait_sweep writes RUN_DIR/.hydra itself, after claiming the directory (gait_sweep.job.write_hydra_record)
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
        # (gait_sweep.job leaves the same keys out of the config hash)
        exclude_keys: [experiment, analysis_report, evaluate_after_training, torch_threads, env.nthread, gait.label]
