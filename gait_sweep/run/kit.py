"""`gait-sweep kit SOURCE ... --out DIR`: what each unfinished job of a run or sweep needs to resume on
another machine, kept as one small folder per job: its config record (.hydra/config.yaml,
overrides.yaml), run.json and its last checkpoint. A training longer than one machine's life is then
continued elsewhere: copy each kept folder into the sweep directory and run the sweep's command again.

    gait-sweep kit runs/budget --out docs/results/budget/resume
    cp -r docs/results/budget/resume/* runs/budget/    # on the next machine, then the same sweep command

Finished jobs (done.json) are not kept: their exported policies and evaluations go with their report.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from gait_sweep.run.rundir import CONFIG, DONE, OVERRIDES, RUN_RECORD, checkpoints, run_dirs

KIT_FILES = (CONFIG, OVERRIDES, Path(RUN_RECORD))


def unfinished(root: Path) -> list[Path]:
    """The run directories under root that hold a checkpoint and no done.json."""
    return [d for d in run_dirs(root) if checkpoints(d) and not (d / DONE).is_file()]


def keep(run_dir: Path, out: Path) -> Path:
    """run_dir's kit in out/<its name>/, its last checkpoint replacing any older one kept there."""
    missing = [str(run_dir / f) for f in KIT_FILES if not (run_dir / f).is_file()]
    if missing:
        raise FileNotFoundError(f"{missing[0]}: missing, so the job cannot be resumed elsewhere")
    last = checkpoints(run_dir)[-1]
    dest = out / run_dir.name
    for f in KIT_FILES:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(run_dir / f, dest / f)
    partial = dest / (last.name + ".part")  # a kit cut off mid-copy never looks whole
    shutil.copyfile(last, partial)
    partial.replace(dest / last.name)
    for old in checkpoints(dest):
        if old.name != last.name:
            old.unlink()
    return dest / last.name


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep kit", description=__doc__.splitlines()[0])
    ap.add_argument("sources", nargs="+", type=Path, help="a run directory or a sweep directory")
    ap.add_argument("--out", type=Path, required=True, help="the folder that holds one kit per job")
    args = ap.parse_args(argv)
    for source in args.sources:
        if not source.is_dir():
            print(f"error: {source}: no such run or sweep directory", file=sys.stderr)
            return 2
    jobs = [job for source in args.sources for job in unfinished(source)]
    if not jobs:
        print(f"{', '.join(map(str, args.sources))}: no unfinished job with a checkpoint; nothing kept")
        return 0
    failed = 0
    for job in jobs:  # one damaged job never costs the others their kit
        try:
            print(f"kept {keep(job, args.out)}")
        except OSError as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed += 1
    if failed < len(jobs):
        print(f"to resume elsewhere: copy each folder of {args.out} into its sweep directory and run the sweep's command")
    if failed:
        print(f"error: {failed} of {len(jobs)} jobs not kept (see above)", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
