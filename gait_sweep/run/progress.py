"""Where a sweep stands: each job, when it ends, appends a line to SWEEP_DIR/progress.jsonl and prints
"sweep: job k of n done (... finished, ... skipped, ... failed), about ... h left", the time left as
`gait-sweep status` prices it: the work left (a resumed job counts only what it has still to train) at
the median wall time of the sweep's finished jobs, spread over the launcher's parallel jobs.

The sweep's validation callback (gait_sweep.run.sweepcheck) announces the job count and start time in
environment variables, which every launcher's job processes inherit.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

SWEEP_JOBS_ENV = "GAIT_SWEEP_SWEEP_JOBS"
SWEEP_START_ENV = "GAIT_SWEEP_SWEEP_START"
SWEEP_DIR_ENV = "GAIT_SWEEP_SWEEP_DIR"
SWEEP_PID_ENV = "GAIT_SWEEP_SWEEP_PID"  # the sweep's own process: a job run there is no launcher's worker
PROGRESS_FILE = "progress.jsonl"
SITTINGS_FILE = "sittings.jsonl"  # one line per sitting of the sweep: its start and its command line
# refused: the job never started (its directory held by another process, or by another config's run);
# interrupted: Ctrl-C or SIGTERM ended it (it resumes); both are named in the line only when they occur
STATUSES = ("finished", "skipped", "failed", "refused", "interrupted")
ALWAYS_SHOWN = ("finished", "skipped", "failed")


@dataclass(frozen=True)
class JobEnd:
    sweep_start: float  # the sweep's start (epoch s): entries of earlier runs of the same sweep differ
    job: str
    status: str  # one of STATUSES
    wall_s: float
    ended: float


def announce_sweep(jobs: int, sweep_dir: Path | None = None, overrides: list[str] | None = None) -> None:
    """Tell this sitting's jobs (by environment) how many they are and when the sweep started, and
    record the sitting's command-line overrides in SWEEP_DIR/sittings.jsonl: a sweep resumed with
    other overrides (a longer budget, another seed list) keeps the record of each."""
    start = time.time()
    os.environ[SWEEP_JOBS_ENV] = str(jobs)
    os.environ[SWEEP_START_ENV] = repr(start)
    os.environ[SWEEP_PID_ENV] = str(os.getpid())
    if sweep_dir is None:
        return
    os.environ[SWEEP_DIR_ENV] = str(sweep_dir)
    try:
        Path(sweep_dir).mkdir(parents=True, exist_ok=True)
        with open(Path(sweep_dir) / SITTINGS_FILE, "a") as f:
            f.write(json.dumps({"start": start, "jobs": jobs, "overrides": list(overrides or [])}) + "\n")
    except OSError:
        pass  # a record only: the sweep runs without it


def in_sweep_process() -> bool:
    """Whether this job runs in the sweep's own process (a one-job launcher runs it there), not in a
    worker the launcher started."""
    return os.environ.get(SWEEP_PID_ENV) == str(os.getpid())


def sittings(sweep_dir: Path) -> list[dict]:
    """The sweep's sittings as recorded (start, jobs, overrides), oldest first; unreadable lines skipped."""
    path = Path(sweep_dir) / SITTINGS_FILE
    out = []
    try:
        lines = path.read_text().splitlines()
    except OSError:
        return out
    for line in lines:
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        if isinstance(entry, dict) and isinstance(entry.get("overrides"), list):
            out.append(entry)
    return out


def job_ends(sweep_dir: Path) -> list[JobEnd]:
    """Every job end SWEEP_DIR/progress.jsonl records, every sitting's; [] where it is missing or damaged."""
    try:
        lines = (Path(sweep_dir) / PROGRESS_FILE).read_text().splitlines()
        return [JobEnd(**json.loads(line)) for line in lines if line.strip()]
    except (OSError, ValueError, TypeError):
        return []


def this_sitting() -> list[JobEnd]:
    """The job ends recorded by the sweep this process announced (none outside a multirun)."""
    sweep_dir, start = os.environ.get(SWEEP_DIR_ENV), os.environ.get(SWEEP_START_ENV)
    if not sweep_dir or not start:
        return []
    return [e for e in job_ends(Path(sweep_dir)) if e.sweep_start == float(start)]


def sweep_verdict(ends: list[JobEnd]) -> tuple[int, str]:
    """The sweep's exit status and closing line: non-zero when a job failed or was refused."""
    failed = [e.job for e in ends if e.status == "failed"]
    refused = [e.job for e in ends if e.status == "refused"]
    if not failed and not refused:
        return 0, ""
    parts = [f"{len(x)} {name} ({', '.join(x)})" for name, x in (("failed", failed), ("refused", refused)) if x]
    return 1, f"sweep ended with {' and '.join(parts)}; the other jobs ran, and the same command resumes"


def progress_line(ends: list[JobEnd], total: int | None, left_h: float | None = None) -> str:
    counts = {s: sum(e.status == s for e in ends) for s in STATUSES}
    done = len(ends)
    head = f"sweep: job {done} of {total} done" if total else f"sweep: job {done} done"
    line = f"{head} ({', '.join(f'{counts[s]} {s}' for s in STATUSES if s in ALWAYS_SHOWN or counts[s])})"
    if left_h is not None and (not total or done < total):
        line += f", about {left_h:.1f} h left (gait-sweep status)"
    return line


def _hours_left(sweep_dir: Path) -> float | None:
    from gait_sweep.run.status import sweep_time_left  # status reads this module's records

    try:
        priced = sweep_time_left(sweep_dir)
    except (OSError, ValueError):  # a damaged multirun.yaml costs the line its estimate only
        return None
    return priced.hours if priced else None


def job_ended(sweep_dir: Path, job: str, status: str, wall_s: float) -> str:
    """Record this job's end and say where the sweep stands."""
    start = float(os.environ.get(SWEEP_START_ENV, "0") or 0)
    total = int(os.environ.get(SWEEP_JOBS_ENV, "0") or 0) or None
    end = JobEnd(sweep_start=start, job=job, status=status, wall_s=round(wall_s, 1), ended=time.time())
    path = Path(sweep_dir) / PROGRESS_FILE
    try:
        with open(path, "a") as f:  # one short line per write: appends from parallel jobs do not interleave
            f.write(json.dumps(asdict(end)) + "\n")
    except OSError:
        pass
    ends = job_ends(Path(sweep_dir)) or [end]
    return progress_line([e for e in ends if e.sweep_start == start], total, _hours_left(Path(sweep_dir)))
