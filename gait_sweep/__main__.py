"""`python -m gait_sweep [overrides]` (or `gait-sweep [train] [overrides]`): compose the config, train,
select the best checkpoint, evaluate it and export its policy, all in one run directory (a multirun
job's directory is named after its overrides). `gait-sweep COMMAND ...` runs the tool's other commands
(gait_sweep.cli)."""

from __future__ import annotations

import errno
import os
import shlex
import signal
import sys
import time
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from gait_sweep.config import CONF_DIR, ConfigError, register_schemas, validate
from gait_sweep.run.stopping import (
    Interrupted,
    ignore_forwarded_interrupt,
    raise_on_sigterm,
    stopped_sweep,
    sweep_stopping,
)

register_schemas()


@hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")
def run(dcfg: DictConfig) -> None:
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    try:
        cfg = validate(dcfg)
    except ConfigError as exc:
        print(f"config error: {exc}", file=sys.stderr)
        _drop_if_empty(run_dir)
        sys.exit(2)
    from gait_sweep.run import progress, resources

    multirun = hc.mode == RunMode.MULTIRUN
    if multirun and "JoblibLauncher" in str(hc.launcher.get("_target_", "")) and not progress.in_sweep_process():
        # a joblib worker must not outlive a killed sweep; the sweep's own process (one job at a time
        # runs there) must not die with the shell that started it
        resources.die_with_parent()
        ignore_forwarded_interrupt()
    if multirun and sweep_stopping(hc.sweep.dir):  # the sweep is being stopped: this job waits for the next sitting
        _drop_if_empty(run_dir)
        return
    cfg = resources.with_threads(cfg, resources.concurrent_jobs(hc.launcher, multirun))
    raise_on_sigterm()
    status, t0, interrupted = "failed", time.time(), None
    try:
        status = _run_claimed(cfg, dcfg, hc, run_dir, multirun)
    except (KeyboardInterrupt, Interrupted) as exc:
        status, interrupted = "interrupted", exc
        print(_interrupted_line(exc, run_dir, cfg), file=sys.stderr, flush=True)
    except SystemExit:
        # in a multirun the job's own failures return a status: an exit raised through it is the
        # launcher's, submitit's pre-emption path (it has checkpointed the job and asked SLURM to requeue
        # it); the requeued job resumes from the run directory's last checkpoint
        if multirun:
            status = "interrupted"
            print(_interrupted_line(None, run_dir, cfg), file=sys.stderr, flush=True)
        raise
    finally:
        if multirun:  # job k of n, and the time left as `gait-sweep status` prices it
            print(progress.job_ended(Path(hc.sweep.dir), run_dir.name, status, time.time() - t0), flush=True)
    if multirun and sweep_stopping(hc.sweep.dir):
        return  # the worker lives on: a launcher that lost it would kill the others mid-iteration
    if interrupted is not None:  # the lock went with the job's exit; the same command resumes
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(128 + (interrupted.signum if isinstance(interrupted, Interrupted) else signal.SIGINT))


def _interrupted_line(exc: BaseException | None, run_dir: Path, cfg) -> str:
    from gait_sweep.run.rundir import checkpoints

    name = "SIGTERM" if isinstance(exc, Interrupted) else "Ctrl-C" if exc is not None else "pre-empted, requeued"
    found = checkpoints(run_dir) if run_dir.is_dir() else []
    at = (f"last checkpoint {found[-1].name} of {cfg.train.max_iterations} iterations" if found
          else "before its first checkpoint")
    return (f"interrupted ({name}): {run_dir}, {at}; the same command resumes it "
            f"({shlex.join(['python', '-m', 'gait_sweep', *sys.argv[1:]])})")


def _run_claimed(cfg, dcfg: DictConfig, hc, run_dir: Path, multirun: bool) -> str:
    """Claim the run directory and train, select and evaluate in it: "finished", "skipped" (already
    complete) or "failed" (recorded in the directory; a single run exits non-zero)."""
    from gait_sweep.run import job, resources
    from gait_sweep.run.rundir import RunDirBusy, RunLock

    try:
        resources.check_memory(cfg)
        resources.check_device(cfg)
        if warning := resources.bf16_warning(cfg, resources.cpu_flags()):
            print(warning, file=sys.stderr, flush=True)
        if cfg.train.distilling:  # every teacher read and checked before the directory is claimed
            from gait_sweep.run.distill import load_teachers

            load_teachers(cfg)
        if cfg.train.init_policy:  # likewise the policy the actor starts from
            from gait_sweep.run.warmstart import read_init_policy

            read_init_policy(cfg)
        if cfg.train.extend_from:  # and the run it goes on from
            from gait_sweep.run.extend import read_source

            read_source(cfg)
        with RunLock(run_dir):
            if not job.claim(run_dir, cfg):
                print(f"{run_dir}: already complete (done.json, same config): skipped", flush=True)
                return "skipped"
            # only now, with the directory claimed for this config, its record of the config is written
            job.write_hydra_record(run_dir, dcfg, hc)
            print(f"run directory: {run_dir}", flush=True)
            try:
                _train_select_evaluate(cfg, run_dir)
            except Exception:  # noqa: BLE001 - recorded in the run directory; a sweep's other jobs go on
                unrecorded = job.mark_failed(run_dir)
                if unrecorded:  # failed.txt could not be written: the traceback goes nowhere else
                    print(unrecorded, file=sys.stderr, end="", flush=True)
                where = "" if unrecorded else f"; traceback in {run_dir / job.FAILED}"
                print(f"error: {job.failure_cause()} (job {run_dir}{where})", file=sys.stderr, flush=True)
                if not multirun:
                    sys.exit(1)
                return "failed"
            job.mark_done(run_dir, cfg)
            return "finished"
    except (ConfigError, RunDirBusy) as exc:
        print(f"config error: {exc}" if isinstance(exc, ConfigError) else f"error: {exc}", file=sys.stderr, flush=True)
        _drop_if_empty(run_dir)
        if not multirun:
            sys.exit(2)
        return "refused"  # nothing of the directory was written; the sweep's other jobs go on
    except OSError as exc:  # the directory cannot be claimed or marked (read-only, disk full): nothing trained
        print(f"error: {run_dir}: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        if not multirun:
            sys.exit(1)
        return "failed"


def _drop_if_empty(run_dir: Path) -> None:
    """A refused run leaves no trace: Hydra made its directory before the config was checked."""
    try:
        run_dir.rmdir()  # only an empty directory goes
    except OSError:
        pass


def _train_select_evaluate(cfg, run_dir: Path) -> None:
    from gait_sweep.policy.export import export_policy
    from gait_sweep.run.evaluation import evaluate_checkpoint, print_report
    from gait_sweep.run.rundir import EVAL_JSON, EVAL_MCAP, EXPORT_DIR, write_eval
    from gait_sweep.run.selection import print_selection, select_checkpoint
    from gait_sweep.run.tb_summary import write_run_summary
    from gait_sweep.run.train import train

    train(cfg, run_dir)
    if cfg.evaluate_after_training:
        selection = select_checkpoint(cfg, run_dir)
        print_selection(selection)
        result = evaluate_checkpoint(cfg, run_dir / selection.chosen,
                                     mcap_path=run_dir / EVAL_MCAP if cfg.eval.mcap else None)
        write_eval(run_dir / EVAL_JSON, result)
        print_report(result)
        write_run_summary(run_dir, cfg, result, step=cfg.train.max_iterations - 1)
        # the chosen policy as files that need no training code and outlive the run directory
        export_policy(cfg, run_dir / selection.chosen, run_dir / EXPORT_DIR)


def _refuse_file_as_directory(argv: list[str]) -> None:
    """hydra.run.dir / hydra.sweep.dir that cannot become a directory (a file, or a path through a file,
    a dangling symlink or a symlink loop): one line, before Hydra's own traceback."""
    for item in argv:
        key, _, value = item.partition("=")
        if key.lstrip("+") not in ("hydra.run.dir", "hydra.sweep.dir") or not value:
            continue
        problem = _not_a_directory(Path(value))
        if problem:
            print(f"error: {key}={value}: {problem}; name a directory for the run", file=sys.stderr)
            sys.exit(2)


def _not_a_directory(path: Path) -> str | None:
    """Why `path` cannot be (or become) a directory, or None."""
    for p in [path, *path.parents]:
        if p.is_symlink():
            try:
                os.stat(p)
            except OSError as exc:
                if exc.errno == errno.ELOOP:
                    return f"{p} is a symlink loop"
                return f"{p} is a symlink to {os.readlink(p)}, which does not exist"
        if p.exists():
            return None if p.is_dir() else f"{p} is a file, not a directory"
    return None


def _config_dirs(argv: list[str]) -> list[Path]:
    """The --config-dir / -cd directories on Hydra's command line."""
    out = []
    for i, item in enumerate(argv):
        if item in ("--config-dir", "-cd") and i + 1 < len(argv):
            out.append(Path(argv[i + 1]))
        elif item.startswith("--config-dir="):
            out.append(Path(item.split("=", 1)[1]))
    return out


def _refuse_unreadable_yaml(argv: list[str]) -> None:
    """A --config-dir YAML that is not plain YAML (a !!python/... tag, a syntax error): one line naming
    the file and the line, before Hydra's loader would end in a traceback. Nothing in it is run."""
    import yaml

    for root in _config_dirs(argv):
        for path in sorted(root.rglob("*.yaml")) if root.is_dir() else []:
            try:
                yaml.safe_load(path.read_text())
            except yaml.MarkedYAMLError as exc:
                mark = exc.problem_mark
                where = f", line {mark.line + 1}" if mark is not None else ""
                print(f"error: {path}{where}: {exc.problem} (config files are plain YAML; no tags run)",
                      file=sys.stderr)
                sys.exit(2)
            except (yaml.YAMLError, OSError, UnicodeDecodeError) as exc:
                print(f"error: {path}: not readable as YAML ({exc})", file=sys.stderr)
                sys.exit(2)


def main() -> None:
    from gait_sweep import cli
    from gait_sweep.run.progress import sweep_verdict, this_sitting

    code = cli.dispatch(sys.argv[1:])
    if code is not None:
        sys.exit(code)
    if sys.argv[1:2] == ["train"]:  # `gait-sweep train [overrides]`: the overrides are Hydra's
        sys.argv = [sys.argv[0], *sys.argv[2:]]
    _refuse_file_as_directory(sys.argv[1:])
    _refuse_unreadable_yaml(sys.argv[1:])
    run()
    if stopped := stopped_sweep():
        sweep_dir, signum = stopped
        saved = sum(e.status == "interrupted" for e in this_sitting())
        print(f"sweep stopped ({signal.Signals(signum).name}): {saved} running job(s) checkpointed where they were; "
              f"the same command resumes", file=sys.stderr, flush=True)
        sys.exit(128 + signum)
    code, line = sweep_verdict(this_sitting())  # a multirun's jobs each returned; say if any did not run
    if code:
        print(line, file=sys.stderr, flush=True)
        sys.exit(code)


if __name__ == "__main__":
    main()
