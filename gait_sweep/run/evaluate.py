"""`gait-sweep evaluate`: evaluate finished runs again, without retraining.

    gait-sweep evaluate RUN_DIR [--checkpoint PATH] [--duration S] [--no-mcap] [eval overrides]
    gait-sweep evaluate SWEEP_DIR eval=speed_sweep       # every finished job of a sweep

Eval overrides: `eval=<preset>` (a file of conf/eval/, e.g. speed_sweep) and `eval.<field>=<value>`;
they replace the run's own eval settings (the rest of its config is its own, .hydra/config.yaml).
`gait=<name>` evaluates the policy on another contact sequence, one it may never have trained on
(conf/gait/<name>.yaml, or DIR/gait/<name>.yaml with --config-dir DIR): a gait set's policy is run on
that gait alone, a single-gait policy with that gait in place of its own.
The run's official evaluation is RUN_DIR/eval.json and eval.mcap (its chosen checkpoint, its eval
settings); anything else writes files of its own beside them, named after what differs:
eval_model_N.json, eval_3s.json, eval_speed_sweep.json, eval_speed_sweep_num_envs=1.json, eval_gait_bound.json
(and .mcap).
On a sweep, a job whose file exists is skipped, so the command resumes, and a job that cannot be
evaluated is said in one line while the others go on (the command then exits 2). A job kept without
its checkpoints (a committed grid job, or a kit's finished job with its export/) is evaluated from its
exported policy, its results at its own root as a report reads them.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from gait_sweep.config import CONF_DIR, Config, ConfigError, EvalConfig, compose_config, load_gait
from gait_sweep.config.composed import find_gait_file
from gait_sweep.config.gait import GAIT_TIMING
from gait_sweep.run.evaluation import evaluate_checkpoint, print_report
from gait_sweep.run.outcome import OutcomeError
from gait_sweep.run.rundir import (
    CONFIG,
    DONE,
    EVAL_JSON,
    EVAL_MCAP,
    RunDirBusy,
    RunLock,
    chosen_checkpoint,
    evaluation_stem,
    kept_sidecar,
    load_run_config,
    run_dirs,
    write_eval,
)
from gait_sweep.run.train import CheckpointError


def apply_gait_override(cfg: Config, name: str, config_dir: Path | None = None) -> Config:
    """The run's config evaluated on gait `name` (module docstring); errors name the file and field."""
    dirs = ([config_dir / "gait"] if config_dir is not None else []) + [CONF_DIR / "gait"]
    try:
        path = find_gait_file(name, dirs)
    except ConfigError as exc:
        raise ConfigError(f"command-line override gait={name}: {exc}") from None
    gait = load_gait(path)
    if gait.is_set:
        raise ConfigError(f"command-line override gait={name}: {path} is a gait set; evaluate one gait at a time")
    # tracked as the run tracks its own gait (a set's members: in the set's timing, as at training),
    # unless a single gait's file states its own, as it would at training
    stated = {} if cfg.gait.is_set else (yaml.safe_load(path.read_text()) or {})
    gait = dataclasses.replace(gait, **{k: getattr(cfg.gait, k) for k in GAIT_TIMING if k not in stated})
    if cfg.gait.is_set:
        gait = dataclasses.replace(cfg.gait, gaits=[gait.name], weights=[], members=[gait])
    return dataclasses.replace(cfg, gait=gait)


def apply_eval_overrides(cfg: Config, overrides: list[str], config_dir: Path | None = None) -> Config:
    """The run's config with its eval settings from `eval=<preset>` (composed as Hydra would, errors
    naming the file or override) and `eval.<field>=<value>` on top (of the preset, or of the run's own);
    `gait=<name>` swaps the gait (apply_gait_override)."""
    for item in overrides:
        key = item.split("=", 1)[0]
        if "=" not in item or not (key in ("eval", "gait") or key.startswith("eval.")):
            raise ConfigError(f"command-line override {item}: evaluation takes eval=<preset>, eval.<field>=<value> "
                              "and gait=<name> only (the rest of the config is the run's own)")
    for item in overrides:
        if item.split("=", 1)[0] == "gait":
            cfg = apply_gait_override(cfg, item.split("=", 1)[1], config_dir)
    overrides = [o for o in overrides if o.split("=", 1)[0] != "gait"]
    preset = [o for o in overrides if o.split("=", 1)[0] == "eval"]
    dotted = [o for o in overrides if o.startswith("eval.")]
    if preset:
        return dataclasses.replace(cfg, eval=compose_config(preset + dotted).eval)
    if not dotted:
        return cfg
    try:
        merged = OmegaConf.merge(OmegaConf.structured(cfg.eval), OmegaConf.from_dotlist([o[5:] for o in dotted]))
        ev = OmegaConf.to_object(merged)
    except (ConfigError, OmegaConfBaseException) as exc:
        raise ConfigError(f"command-line override {' '.join(dotted)}: {str(exc).splitlines()[0]}") from None
    assert isinstance(ev, EvalConfig)
    return dataclasses.replace(cfg, eval=ev)


def evaluate_run(run_dir: Path, cfg: Config, stem: str, checkpoint: Path | None = None,
                 duration: float | None = None, mcap: bool = True) -> Path:
    """Evaluate one finished run under `cfg` (its config with the eval overrides applied) into
    RUN_DIR/<stem>.json (and .mcap); returns the result file written."""
    ckpt = checkpoint or chosen_checkpoint(run_dir)
    if not Path(ckpt).is_file():
        raise FileNotFoundError(f"{ckpt}: no such checkpoint")
    json_name, mcap_name = (EVAL_JSON, EVAL_MCAP) if stem == "eval" else (f"{stem}.json", f"{stem}.mcap")
    mcap_path = run_dir / mcap_name if cfg.eval.mcap and mcap else None
    # one process at a time in a run directory: a second evaluation, or one beside the job's own
    # evaluation stage, would write the same .part files
    with RunLock(run_dir):
        result = evaluate_checkpoint(cfg, ckpt, duration, mcap_path=mcap_path)
        write_eval(run_dir / json_name, result)
    print_report(result)
    return run_dir / json_name


def evaluate_exported(policies: list[tuple[Path, Path]], args) -> int:
    """Each exported policy (gait_sweep.policy.export), given as (its sidecar, where its results go), under
    the eval overrides; returns how many could not be evaluated (each said in one line, the others go on)."""
    from gait_sweep.policy.export import load_exported

    failed = 0
    for k, (side, out) in enumerate(policies, start=1):
        try:
            cfg, onnx_path = load_exported(side)
            cfg = apply_eval_overrides(cfg, args.overrides, args.config_dir)
            duration = args.duration if args.duration != cfg.eval.duration_s else None
            stem = evaluation_stem(None, duration, args.overrides)
            mcap = out / f"{stem}.mcap" if cfg.eval.mcap and not args.no_mcap else None
            result = evaluate_checkpoint(cfg, onnx_path, duration, mcap_path=mcap)
        except (ConfigError, FileNotFoundError, OutcomeError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed += 1
            continue
        write_eval(out / f"{stem}.json", result)
        print_report(result)
        print(f"[{k}/{len(policies)}] {out.name}: {stem}.json", flush=True)
    return failed


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="gait-sweep evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path, help="a run directory, a sweep directory (every finished job), or an "
                    "exported policy (its policy.json, its folder, or a folder of them)")
    ap.add_argument("overrides", nargs="*", help="eval=<preset> and eval.<field>=<value>, e.g. eval=speed_sweep")
    ap.add_argument("--checkpoint", type=Path, default=None,
                    help="default: the run's chosen checkpoint (selection.json), else its last")
    ap.add_argument("--duration", type=float, default=None, help="seconds per command (default: eval config)")
    ap.add_argument("--no-mcap", action="store_true", help="skip the per-step MCAP log")
    ap.add_argument("--config-dir", type=Path, default=None, help="where gait=<name> looks first (DIR/gait/<name>.yaml)")
    args = ap.parse_args(argv)
    root = args.run_dir
    found = run_dirs(root) if root.is_dir() else []
    # a job kept without its checkpoints acts from its exported policy
    kept = {d: side for d in found if (side := kept_sidecar(d)) is not None}
    runs = [d for d in found if d not in kept]
    single = (root / CONFIG).is_file() and not kept
    failed = evaluate_exported([(side, d) for d, side in kept.items()], args) if kept else 0
    if not found:
        from gait_sweep.policy.export import exported_policies

        sidecars = exported_policies(root)
        if sidecars:
            if evaluate_exported([(side, side.parent) for side in sidecars], args):
                sys.exit(2)
            return
        print(f"error: {root}: not a gait_sweep run or sweep directory (no {CONFIG}) nor an exported policy "
              "(no policy.json)", file=sys.stderr)
        sys.exit(2)
    failed += _evaluate_runs(runs, args, single)
    if failed:
        print(f"error: {failed} of {len(found)} jobs not evaluated (see above); the others were", file=sys.stderr)
        sys.exit(2)


def _evaluate_runs(runs: list[Path], args, single: bool) -> int:
    """Each run evaluated from its checkpoint; how many could not be (one line each: the others go on)."""
    t0, done, failed = time.time(), 0, 0
    for k, run in enumerate(runs, start=1):
        try:
            cfg = apply_eval_overrides(load_run_config(run), args.overrides, args.config_dir)
            duration = args.duration if args.duration != cfg.eval.duration_s else None
            stem = evaluation_stem(args.checkpoint, duration, args.overrides)
            if not single:
                if not (run / DONE).is_file():
                    print(f"[{k}/{len(runs)}] {run.name}: not finished (no {DONE}): skipped", flush=True)
                    continue
                if stem != "eval" and (run / f"{stem}.json").is_file():
                    print(f"[{k}/{len(runs)}] {run.name}: {stem}.json exists: skipped", flush=True)
                    continue
            written = evaluate_run(run, cfg, stem, args.checkpoint, args.duration, not args.no_mcap)
        except RunDirBusy as exc:
            print(f"error: {exc}", file=sys.stderr)
            if single:
                sys.exit(2)
            continue  # a sweep's busy job (still training, or evaluated elsewhere): the others go on
        except (ConfigError, FileNotFoundError, OutcomeError, CheckpointError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            if single:
                sys.exit(2)
            failed += 1
            continue
        done += 1
        print(f"[{k}/{len(runs)}] {run.name}: {written.name} ({(time.time() - t0) / done:.0f} s per run so far)",
              flush=True)
    return failed


if __name__ == "__main__":
    main()
