"""A training's TensorBoard scalars, read back (the load step for the training figures and for
questions about how a metric moved during training).

    python -m analysis.load.trainlog RUN_DIR [RUN_DIR ...] --tags 'Gait/*/gait_match' --at 200 600 [--window 10]

prints, per run and tag, the tag's mean over iterations [at - window, at] for each `at`: how a
training metric moved, without TensorBoard. A job kept without its run directory (a report's
`policies/<job>/`) keeps its curves as `training.csv` (save_training), which is read back the same way.
"""

from __future__ import annotations

import argparse
import fnmatch
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from analysis.load.sweep import load_sweep


class _ResumePurges(logging.Filter):
    """Drops the accumulator's warning that it purged the steps a resumed sitting logs again: keeping the
    later sitting's values is what `scalars` wants, and a kit build would print one per tag per resume."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith("Detected out of order event.step")


_TB_LOG = logging.getLogger("tensorboard")
_TB_LOG.setLevel(logging.WARNING)  # its directory watcher chats at INFO
_TB_LOG.addFilter(_ResumePurges())

TRAINING_CSV = "training.csv"
RESUMED = "resumed"  # training.csv's column: 1 at each iteration where a later sitting began


def _event_files(run_dir: Path) -> list[Path]:
    return sorted(f for f in Path(run_dir).glob("events.out.tfevents.*") if not f.name.endswith(".summary"))


def _kept(run_dir: Path) -> pd.DataFrame | None:
    """The job's training.csv: a kept job's curves, or in a run extended from a kept job (train.extend_from)
    its source's, which its own event files go on from; None without one."""
    path = Path(run_dir) / TRAINING_CSV
    return pd.read_csv(path, index_col="iteration") if path.is_file() else None


def scalars(run_dir: Path) -> dict[str, pd.Series]:
    """Every scalar of a run's TensorBoard event files, tag -> Series indexed by iteration (every event
    is kept: no reservoir down-sampling; a resumed run's repeated steps keep their last value); a kept
    job's from its training.csv, and a run extended from one from both, the events where they overlap."""
    kept = _kept(run_dir)
    out = {} if kept is None else {tag: kept[tag].dropna().rename(tag) for tag in kept.columns if tag != RESUMED}
    if not _event_files(run_dir):
        return out
    ea = EventAccumulator(str(run_dir), size_guidance={"scalars": 0})  # 0: keep all events
    ea.Reload()
    for tag in ea.Tags().get("scalars", []):
        ev = ea.Scalars(tag)
        s = pd.Series([e.value for e in ev], index=[e.step for e in ev], name=tag)
        s = s[~s.index.duplicated(keep="last")]
        if tag in out:
            s = pd.concat([out[tag][out[tag].index < s.index.min()], s])
        out[tag] = s.sort_index()
    return out


def resume_points(run_dir: Path) -> list[int]:
    """The iterations at which a training was resumed from a checkpoint: where each event file after the
    first begins (each one, after a kept job's training.csv). Just after one, every env starts a fresh
    episode, so the few episodes that end in the first iterations are the short ones (falls): the mean
    episode reward dips there."""
    kept = _kept(run_dir)
    starts = [int(i) for i in kept.index[kept[RESUMED] == 1]] if kept is not None and RESUMED in kept else []
    logged = []
    for f in _event_files(run_dir):
        ea = EventAccumulator(str(f), size_guidance={"scalars": 0})
        ea.Reload()
        # a tag logged against wall time (".../time") has seconds for steps, not iterations
        steps = [e.step for tag in ea.Tags().get("scalars", []) if not tag.endswith("/time") for e in ea.Scalars(tag)]
        if steps:
            logged.append(min(steps))
    logged = sorted(set(logged))
    return sorted(set(starts + (logged if kept is not None else logged[1:])))


def save_training(run_dir: Path, folder: Path) -> Path | None:
    """A run's training curves as folder/training.csv: every scalar logged per iteration (not the
    evaluation's one-off points, not those logged against wall time), one row per iteration, with the
    resume points, so the training figures can be drawn again once the run directory is gone. None
    where the run logged no scalars."""
    per_iteration = {tag: s for tag, s in scalars(run_dir).items()
                     if not tag.startswith("eval/") and not tag.endswith("/time")}
    if not per_iteration:
        return None
    frame = pd.DataFrame(per_iteration).sort_index()
    frame.index.name = "iteration"
    frame[RESUMED] = frame.index.isin(resume_points(run_dir)).astype(int)
    path = Path(folder) / TRAINING_CSV
    frame.to_csv(path, float_format="%.6g")
    return path


def windowed(series: pd.Series, at: int, window: int) -> float | None:
    """The mean of a scalar over iterations [at - window, at]; None where it has no value there."""
    part = series[(series.index >= at - window) & (series.index <= at)]
    return float(part.mean()) if len(part) else None


@dataclass(frozen=True)
class Curves:
    """One job's training scalars, for a figure of several sweeps."""

    group: int  # colour index: one per sweep, and per gait where a sweep holds several
    label: str
    seed: int
    scalars: dict[str, pd.Series]
    policy_dt: float  # s: episode lengths logged in policy steps are drawn in seconds


def sweep_curves(sweeps: list[Path]) -> list[Curves]:
    """Every job of the given sweep directories (a study row, or any `-m` sweep) that logged scalars."""
    out: list[Curves] = []
    groups: dict[tuple[Path, str], int] = {}  # (sweep, label) -> colour index
    for d in sweeps:
        if not d.is_dir():
            continue
        jobs = sorted(load_sweep(d).jobs, key=lambda j: (j.gait, j.seed))
        several_gaits = len({j.gait for j in jobs}) > 1
        for job in jobs:
            s = scalars(job.dir)
            if s:
                label = f"{d.name} {job.gait}" if several_gaits else d.name
                out.append(Curves(groups.setdefault((d, label), len(groups)), label, job.seed, s, job.policy_dt))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.load.trainlog", description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="run directories (each holds its event files)")
    ap.add_argument("--tags", nargs="+", default=["Metrics/gait_match"], help="tags or glob patterns")
    ap.add_argument("--at", nargs="+", type=int, required=True, help="iterations to report")
    ap.add_argument("--window", type=int, default=10, help="iterations averaged before each --at")
    args = ap.parse_args(argv)
    for run in args.runs:
        if not run.is_dir():
            print(f"error: {run}: no such run directory", file=sys.stderr)
            return 2
        data = scalars(run)
        tags = sorted(t for t in data if any(fnmatch.fnmatchcase(t, p) for p in args.tags))
        if not tags:
            print(f"error: {run}: no scalar matches {' '.join(args.tags)}", file=sys.stderr)
            return 2
        print(run)
        for tag in tags:
            values = [windowed(data[tag], a, args.window) for a in args.at]
            print(f"  {tag:40s} " + "  ".join(f"it {a}: {'-' if v is None else f'{v:.3f}'}" for a, v in zip(args.at, values)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
