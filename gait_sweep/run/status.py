"""`gait-sweep status SWEEP_DIR ...`: where a sweep stands, read without touching it.

Each job of the sweep is finished (done.json), running (its directory's lock held by a live process),
failed (failed.txt), interrupted (a checkpoint to resume from), claimed (a directory and no checkpoint
yet: it starts afresh) or not started. The jobs not started are named from the sweep's own record
(multirun.yaml: the command line's overrides and the sweeper's params), so a grid carried between
machines as a kit shows what is left. The time left is the finished jobs' median wall time times the
work left, spread over the launcher's parallel jobs: an estimate, said as one.

    gait-sweep status runs/pd_clocked            # the jobs not finished, then the count and time left
    gait-sweep status runs/pd_clocked --all      # every job
    gait-sweep status runs/pd_clocked --json     # one object per job, for scripts
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

from omegaconf import OmegaConf

from gait_sweep.run.progress import job_ends
from gait_sweep.run.rundir import CONFIG, DONE, FAILED, MULTIRUN, checkpoints, kept_policy, lock_holder, run_dirs

# kept: a job kept as its exported policy and evaluation, without checkpoints or done.json (a report's copy)
STATES = ("finished", "kept", "running", "failed", "interrupted", "claimed", "not started")
SUBDIR_BY_OVERRIDES = "${hydra.job.override_dirname}"  # conf/config.yaml's hydra.sweep.subdir


@dataclass(frozen=True)
class JobState:
    name: str  # the job's directory name
    state: str  # one of STATES
    checkpoint: int | None = None  # the iteration of its last checkpoint
    iterations: int | None = None  # its train.max_iterations
    pid: int | None = None  # the process that holds it, while running
    detail: str = ""  # a failed job's error line

    @property
    def work_left(self) -> float:
        """The fraction of a whole job still to train."""
        if self.state in ("finished", "kept"):
            return 0.0
        if self.checkpoint is None or not self.iterations:
            return 1.0
        return max(0.0, 1.0 - (self.checkpoint + 1) / self.iterations)


def job_state(run_dir: Path, locks: bool = True) -> JobState:
    """run_dir's state; without locks, a running job reads as the interrupted or claimed one it would
    be (the same work left), and no lock file is looked at."""
    name = Path(run_dir).name
    found = checkpoints(run_dir)
    last = int(found[-1].stem.split("_")[1]) if found else None
    iterations = _max_iterations(run_dir)
    if (Path(run_dir) / DONE).is_file():
        return JobState(name, "finished", last, iterations)
    pid = lock_holder(run_dir) if locks else None
    if pid is not None:
        return JobState(name, "running", last, iterations, pid=pid)
    failed = Path(run_dir) / FAILED
    if failed.is_file():
        lines = [x for x in failed.read_text(errors="replace").splitlines() if x.strip()]
        return JobState(name, "failed", last, iterations, detail=lines[-1].strip() if lines else "")
    if kept_policy(run_dir):
        return JobState(name, "kept", None, iterations)
    return JobState(name, "interrupted" if found else "claimed", last, iterations)


def _max_iterations(run_dir: Path) -> int | None:
    try:
        value = OmegaConf.select(OmegaConf.load(Path(run_dir) / CONFIG), "train.max_iterations")
    except Exception:  # noqa: BLE001 - a record unreadable here only costs the job its progress figure
        return None
    return int(value) if isinstance(value, int) else None


def _multirun(sweep_dir: Path):
    path = Path(sweep_dir) / MULTIRUN
    if not path.is_file():
        return None
    try:
        hc = OmegaConf.load(path).hydra
        if not OmegaConf.is_dict(hc):
            raise TypeError("hydra is not a mapping")
        return hc
    except Exception as exc:  # noqa: BLE001 - omegaconf's and yaml's errors share no base
        why = " ".join(str(exc).split())
        raise ValueError(f"{path}: not a readable Hydra record ({type(exc).__name__}: {why})") from None


def expected_jobs(sweep_dir: Path) -> list[str] | None:
    """The directory names of every job of the sweep's last sitting, as Hydra names them (its
    override_dirname: the job's overrides less the excluded keys, sorted, joined); None where the sweep
    left no multirun.yaml or names its job directories some other way."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from gait_sweep.run.sweepcheck import sweep_overrides

    hc = _multirun(sweep_dir)
    sweep = hc.get("sweep") if hc is not None else None
    if not OmegaConf.is_dict(sweep) or OmegaConf.to_container(sweep, resolve=False).get("subdir") != SUBDIR_BY_OVERRIDES:
        return None
    try:
        naming = hc.job.config.override_dirname
        params = OmegaConf.to_container(hc.sweeper, resolve=False).get("params") or {}
        parser = OverridesParser.create()
        names = []
        for job in sweep_overrides([str(t) for t in hc.overrides.task], params):
            lines = sorted(o.input_line for o in parser.parse_overrides(job)
                           if o.key_or_group not in naming.exclude_keys)
            names.append(naming.item_sep.join(lines).replace("=", naming.kv_sep))
    except Exception as exc:  # noqa: BLE001 - a damaged record: said in one line, as the file's
        why = " ".join(str(exc).split())
        raise ValueError(f"{Path(sweep_dir) / MULTIRUN}: hydra.overrides, hydra.sweeper.params or "
                         f"hydra.job.config.override_dirname unreadable ({type(exc).__name__}: {why})") from None
    return names


def parallel_jobs(sweep_dir: Path) -> int:
    """How many jobs the sweep's launcher runs at once (joblib's n_jobs; 1 where it does not say)."""
    hc = _multirun(sweep_dir)
    n = OmegaConf.select(hc, "launcher.n_jobs", default=None) if hc is not None else None
    return n if isinstance(n, int) and n > 0 else 1


def sweep_states(sweep_dir: Path, locks: bool = True) -> list[JobState]:
    """Every job: the sweep's expected ones in its order, then any other job directory found in it
    (one of an earlier sitting's); a run directory given for a sweep is its one job."""
    if (Path(sweep_dir) / CONFIG).is_file():
        return [job_state(sweep_dir, locks)]
    found = {d.name: d for d in run_dirs(sweep_dir) if d.parent == Path(sweep_dir)}
    expected = expected_jobs(sweep_dir) or []
    states = [job_state(found[n], locks) if n in found else JobState(n, "not started") for n in expected]
    return states + [job_state(d, locks) for n, d in sorted(found.items()) if n not in set(expected)]


def finished_wall_s(sweep_dir: Path) -> list[float]:
    """The wall times progress.jsonl recorded for the jobs that trained to their end."""
    return [e.wall_s for e in job_ends(sweep_dir) if e.status == "finished"]


def _items(name: str) -> dict[str, str]:
    """A job directory name's overrides, key -> value (a comma inside a list value does not split)."""
    return dict(item.partition("=")[::2] for item in re.split(r",(?=[\w.+~/-]+=)", name))


def varying_keys(names: list[str]) -> list[str]:
    """The override keys that tell the jobs apart: those whose value differs between them, or that some
    job lacks."""
    items = [_items(n) for n in names]
    keys = list(dict.fromkeys(k for i in items for k in i))
    return [k for k in keys if len({i.get(k) for i in items}) > 1]


def label(name: str, keys: list[str]) -> str:
    """The job by its varying overrides (`constraints=hard gait=pace seed=2`); its name where none vary."""
    items = _items(name)
    return " ".join(f"{k}={items[k]}" for k in keys if k in items) or name


def describe(job: JobState) -> str:
    at = f"model_{job.checkpoint}" if job.checkpoint is not None else "no checkpoint yet"
    of = f" of {job.iterations} iterations" if job.iterations else ""
    if job.state == "running":
        return f"{at}{of}, pid {job.pid}" if job.pid and job.pid > 0 else f"{at}{of}"
    if job.state == "interrupted":
        return f"resumes from {at}{of}"
    if job.state == "failed":
        return job.detail
    if job.state == "claimed":
        return "starts afresh"
    if job.state == "kept":
        return "its exported policy and evaluation, no checkpoint"
    return ""


@dataclass(frozen=True)
class TimeLeft:
    """What is left of a sweep, priced: an estimate from its finished jobs, said as one."""

    jobs: float  # whole jobs' work left
    per_job_s: float  # the median wall time of the finished jobs
    finished: int  # how many finished jobs that median is of
    parallel: int  # jobs at a time

    @property
    def hours(self) -> float:
        return self.jobs * self.per_job_s / self.parallel / 3600

    def __str__(self) -> str:
        return (f"about {self.hours:.1f} h ({self.jobs:.1f} jobs' work at {self.per_job_s / 60:.0f} min a job, the "
                f"median of {self.finished} finished, {self.parallel} at a time)")


def time_left(states: list[JobState], wall_s: list[float], parallel: int) -> TimeLeft | None:
    """The work left priced at the finished jobs' median wall time; None with nothing left or no price."""
    left = sum(j.work_left for j in states)
    if not left or not wall_s:
        return None
    at_once = min(parallel, max(1, sum(j.state != "finished" for j in states)))
    return TimeLeft(left, statistics.median(wall_s), len(wall_s), at_once)


def sweep_time_left(sweep_dir: Path) -> TimeLeft | None:
    """The time left of the sweep in sweep_dir, read without looking at its locks (a job may call it)."""
    return time_left(sweep_states(sweep_dir, locks=False), finished_wall_s(sweep_dir), parallel_jobs(sweep_dir))


def summary(states: list[JobState], wall_s: list[float], parallel: int) -> list[str]:
    counts = {s: sum(j.state == s for j in states) for s in STATES}
    head = f"{len(states)} job{'s' * (len(states) != 1)}: " + ", ".join(f"{counts[s]} {s}" for s in STATES if counts[s])
    left = sum(j.work_left for j in states)
    if not left:
        return [head, "nothing left to train"]
    priced = time_left(states, wall_s, parallel)
    if priced is None:
        return [head, f"{left:.1f} jobs' work left; no finished job's wall time recorded yet to price it"]
    return [head, f"time left: {priced}"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep status", description=__doc__.splitlines()[0])
    ap.add_argument("sweeps", nargs="+", type=Path, help="a sweep directory (hydra.sweep.dir), or one run's")
    ap.add_argument("--all", action="store_true", help="list the finished jobs too")
    ap.add_argument("--json", action="store_true", help="one JSON object per job and line, nothing else")
    args = ap.parse_args(argv)
    for sweep in args.sweeps:
        if not sweep.is_dir():
            print(f"error: {sweep}: no such sweep directory", file=sys.stderr)
            return 2
    try:
        report = [(sweep, sweep_states(sweep)) for sweep in args.sweeps]
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for sweep, states in report:
        if args.json:
            for job in states:
                print(json.dumps({"sweep": str(sweep), **asdict(job)}))
            continue
        if not states:
            print(f"{sweep}: no job of a sweep here (no multirun.yaml, no job directory)")
            continue
        keys = varying_keys([j.name for j in states])
        print(f"{sweep}:")
        for job in states:
            if args.all or job.state not in ("finished", "kept"):
                shown = f"{label(job.name, keys):<48} " if len(states) > 1 else ""  # one run: its name heads the lines
                print(f"  {job.state:<12} {shown}{describe(job)}".rstrip())
        for line in summary(states, finished_wall_s(sweep), parallel_jobs(sweep)):
            print(f"  {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
