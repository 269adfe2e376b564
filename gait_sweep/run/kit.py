"""`gait-sweep kit SOURCE ... --out DIR`: what each job of a run or sweep needs to carry on on another
machine, kept as one small folder per job.

- An unfinished job: its config record (.hydra/config.yaml, overrides.yaml), run.json and its last
  checkpoint, so the same command resumes it there.
- A finished job (done.json): its records, its evaluations, its exported policy and its training curves
  as training.csv (about 0.5 MB for a torque job; --events keeps TensorBoard's event files instead, about
  1.3 MB more), and no checkpoint, so the same command skips it there and the sweep's report still has
  its tables, policy and training curves. Its eval.mcap (about 35 MB), which the footfall diagrams and
  animations are drawn from, only with --mcap: a report made before the move keeps those pictures.
  With --checkpoint its last checkpoint too (about 1.4 MB), so that `train.extend_from=DIR/JOB` trains
  it further there without training its iterations again; its policy still acts from export/, the
  checkpoints it was chosen among being gone. (--no-finished leaves finished jobs out.)

A sweep directory's own records come too: its multirun.yaml (less hydra.runtime, which names this
machine's paths), progress.jsonl and sittings.jsonl, so `gait-sweep status` on the kit names the jobs not
started and prices the time left, and the next machine's sweep keeps the wall times of the earlier ones.

A sweep longer than one machine's life is then one sweep over several: copy the kept folders into the
sweep directory on the next machine and run the sweep's command again.

    gait-sweep kit runs/torque_grid --out docs/results/grid_kit
    cp -r docs/results/grid_kit/* runs/torque_grid/    # on the next machine, then the same sweep command
"""

from __future__ import annotations

import argparse
import functools
import shutil
import sys
from pathlib import Path

from omegaconf import OmegaConf

from gait_sweep.run import rundir
from gait_sweep.run.progress import PROGRESS_FILE, SITTINGS_FILE
from gait_sweep.run.rundir import CONFIG, DONE, MULTIRUN, OVERRIDES, RUN_RECORD, checkpoints, run_dirs

KIT_FILES = (CONFIG, OVERRIDES, Path(RUN_RECORD))
# what a finished job's report reads besides its records and its training curves
FINISHED_GLOBS = (DONE, rundir.SELECTION, "eval*.json", rundir.TEACHERS_RECORD, rundir.INIT_RECORD,
                  *(f"{rundir.EXPORT_DIR}/{f}" for f in rundir.POLICY_FILES))
EVENTS = "events.out.tfevents.*"
SWEEP_RECORDS = (MULTIRUN, PROGRESS_FILE, SITTINGS_FILE)


def unfinished(root: Path) -> list[Path]:
    """The run directories under root that hold a checkpoint and no done.json."""
    return [d for d in run_dirs(root) if checkpoints(d) and not (d / DONE).is_file()]


def finished(root: Path) -> list[Path]:
    return [d for d in run_dirs(root) if (d / DONE).is_file()]


def _copy(src: Path, dest: Path) -> None:
    """src to dest through a .part file, so that a kit cut off mid-copy never looks whole."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    partial = dest.with_name(dest.name + ".part")
    shutil.copyfile(src, partial)
    partial.replace(dest)


def _records(run_dir: Path, dest: Path) -> None:
    missing = [str(run_dir / f) for f in KIT_FILES if not (run_dir / f).is_file()]
    if missing:
        raise FileNotFoundError(f"{missing[0]}: missing, so the job cannot be carried on elsewhere")
    for f in KIT_FILES:
        _copy(run_dir / f, dest / f)


def keep_sweep_record(src: Path, out: Path) -> Path:
    """One of a sweep's own records kept in out; multirun.yaml without hydra.runtime (this machine's paths)."""
    if src.name != MULTIRUN:
        _copy(src, out / src.name)
        return out / src.name
    record = OmegaConf.load(src)
    record.hydra.pop("runtime", None)
    out.mkdir(parents=True, exist_ok=True)
    rundir.write_text(out / src.name, OmegaConf.to_yaml(record))
    return out / src.name


def keep(run_dir: Path, out: Path) -> Path:
    """An unfinished run_dir's kit in out/<its name>/, its last checkpoint replacing any older one kept there."""
    dest = out / run_dir.name
    _records(run_dir, dest)
    last = checkpoints(run_dir)[-1]
    _copy(last, dest / last.name)
    for old in checkpoints(dest):
        if old.name != last.name:
            old.unlink()
    return dest / last.name


def keep_finished(run_dir: Path, out: Path, mcap: bool = False, events: bool = False, checkpoint: bool = False) -> Path:
    """A finished run_dir's kit in out/<its name>/: its records, evaluations, export and training curves
    (training.csv, or with events the event files themselves where it has them; with mcap its eval.mcap
    too; with checkpoint its last checkpoint); a checkpoint, event file or training.csv kept there from
    before is dropped or replaced."""
    from analysis.load.trainlog import TRAINING_CSV, save_training

    dest = out / run_dir.name
    _records(run_dir, dest)
    for pattern in FINISHED_GLOBS + ((EVENTS,) if events else ()) + ((rundir.EVAL_MCAP,) if mcap else ()):
        for f in sorted(run_dir.glob(pattern)):
            if f.is_file() and not f.name.endswith(".part"):
                _copy(f, dest / f.relative_to(run_dir))
    sources = {f.name for f in run_dir.glob(EVENTS)} if events else set()
    for old in dest.glob(EVENTS):  # an older kit's, or ones this kit replaces with training.csv
        if old.name not in sources:
            old.unlink()
    if sources:
        (dest / TRAINING_CSV).unlink(missing_ok=True)  # the event files are the curves now
    else:
        save_training(run_dir, dest)  # from the events, or a kept job's own training.csv
    last = checkpoints(run_dir)[-1:] if checkpoint else []
    for f in last:
        _copy(f, dest / f.name)
    for old in checkpoints(dest):
        if old.name not in (f.name for f in last):
            old.unlink()
    return dest


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep kit", description=__doc__.splitlines()[0])
    ap.add_argument("sources", nargs="+", type=Path, help="a run directory or a sweep directory")
    ap.add_argument("--out", type=Path, required=True, help="the folder that holds one kit per job")
    ap.add_argument("--no-finished", action="store_true", help="keep only the unfinished jobs")
    ap.add_argument("--events", action="store_true", help="keep a finished job's TensorBoard event files "
                                                          "instead of its training.csv")
    ap.add_argument("--mcap", action="store_true", help="keep a finished job's eval.mcap too (its footfall "
                                                        "diagrams and animations; about 35 MB a torque job)")
    ap.add_argument("--checkpoint", action="store_true", help="keep a finished job's last checkpoint too (about "
                    "1.4 MB), so train.extend_from can train it further elsewhere")
    args = ap.parse_args(argv)
    if args.out.exists() and not args.out.is_dir():
        print(f"error: {args.out}: not a directory, so no kit can be kept there", file=sys.stderr)
        return 2
    for source in args.sources:
        if not source.is_dir():
            print(f"error: {source}: no such run or sweep directory", file=sys.stderr)
            return 2
    jobs = [(job, keep) for source in args.sources for job in unfinished(source)]
    if not args.no_finished:
        done = functools.partial(keep_finished, mcap=args.mcap, events=args.events, checkpoint=args.checkpoint)
        jobs += [(job, done) for source in args.sources for job in finished(source)]
    if not jobs:
        print(f"{', '.join(map(str, args.sources))}: no job with a checkpoint or done.json; nothing kept")
        return 0
    records_failed = _sweep_records(args.sources, args.out)
    failed = 0
    for job, kept in jobs:  # one damaged job never costs the others their kit
        try:
            where = kept(job, args.out)
            print(f"kept {where}" + ("" if kept is keep else " (finished)"))
        except OSError as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed += 1
    if failed < len(jobs):
        print(f"to carry on elsewhere: copy what {args.out} holds into its sweep directory and run the sweep's "
              "command (finished jobs are skipped, unfinished ones resume)")
    if failed:
        print(f"error: {failed} of {len(jobs)} jobs not kept (see above)", file=sys.stderr)
    return 2 if failed or records_failed else 0


def _sweep_records(sources: list[Path], out: Path) -> bool:
    """The one sweep's records kept (several sweeps' would overwrite each other: left out, said so);
    whether one could not be kept."""
    found = [[s / name for name in SWEEP_RECORDS if (s / name).is_file()] for s in sources]
    found = [f for f in found if f]
    if len(found) > 1:
        print(f"{', '.join(str(f[0].parent) for f in found)}: several sweeps' records (multirun.yaml, "
              f"progress.jsonl) would overwrite each other in {out}; none kept")
        return False
    failed = False
    for src in found[0] if found else ():
        try:
            print(f"kept {keep_sweep_record(src, out)}")
        except Exception as exc:  # noqa: BLE001 - omegaconf's and yaml's errors share no base; the jobs go on
            print(f"error: {src}: not kept ({type(exc).__name__}: {' '.join(str(exc).split())})", file=sys.stderr)
            failed = True
    return failed


if __name__ == "__main__":
    raise SystemExit(main())
