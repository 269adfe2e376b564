"""`gait-sweep status`: each job's state read from its directory without touching it (a live lock is
running, a checkpoint without one resumes, failed.txt failed, done.json finished), the jobs not started
named from the sweep's multirun.yaml, and the time left priced from the finished jobs' wall times.
Real sweeps' states are checked in test_resume.py."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from gait_sweep.run import rundir
from gait_sweep.run.rundir import RunLock, lock_holder
from gait_sweep.run.status import JobState, job_state, main, summary

NAME = "constraints={c},gait={g},seed=0"
MULTIRUN = """hydra:
  sweep:
    dir: {root}
    subdir: ${{hydra.job.override_dirname}}
  launcher:
    n_jobs: 2
  sweeper:
    params:
      gait: trot,pace
      constraints: soft,hard
  overrides:
    task:
    - +experiment=laptop
    - seed=0
  job:
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - experiment
"""


def _job(root: Path, name: str, saved: tuple[int, ...] = (), iterations: int = 10) -> Path:
    job = root / name
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "config.yaml").write_text(f"train:\n  max_iterations: {iterations}\n")
    for it in saved:
        (job / f"model_{it}.pt").write_bytes(b"weights")
    return job


@pytest.mark.parametrize("proc_locks", [True, False], ids=["proc-locks", "probe"])
def test_a_held_lock_is_running_and_a_checkpoint_without_one_resumes(tmp_path, monkeypatch, proc_locks):
    if not proc_locks or not rundir.PROC_LOCKS.is_file():
        monkeypatch.setattr(rundir, "PROC_LOCKS", tmp_path / "no_proc_locks")
    job = _job(tmp_path, "a", saved=(0, 5))
    with RunLock(job):
        assert lock_holder(job) == os.getpid()
        assert job_state(job) == JobState("a", "running", 5, 10, pid=os.getpid())
    assert lock_holder(job) is None  # the lock went with its holder; the file stays
    assert (job / "lock").is_file() and job_state(job) == JobState("a", "interrupted", 5, 10)
    assert job_state(job).work_left == pytest.approx(0.4)


def test_the_sweep_names_its_jobs_not_started_and_prices_what_is_left(tmp_path, capsys):
    (tmp_path / "multirun.yaml").write_text(MULTIRUN.format(root=tmp_path))
    _job(tmp_path, NAME.format(c="soft", g="trot"), saved=(9,))
    (tmp_path / NAME.format(c="soft", g="trot") / "done.json").write_text("{}")
    (tmp_path / "progress.jsonl").write_text("\n".join(json.dumps({"sweep_start": 1.0, "ended": 2.0, **e}) for e in (
        {"job": "x", "status": "finished", "wall_s": 600.0}, {"job": "y", "status": "skipped", "wall_s": 0.1},
        {"job": "z", "status": "finished", "wall_s": 1800.0}, {"job": "w", "status": "finished", "wall_s": 1200.0})))
    failed = _job(tmp_path, NAME.format(c="hard", g="trot"), saved=(0,))
    (failed / "failed.txt").write_text("Traceback (most recent call last):\n  ...\nCheckpointError: model_0.pt: truncated\n")
    _job(tmp_path, "seed=7", saved=())  # an earlier sitting's job, not in this one's record
    assert main([str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"{tmp_path}:"
    rows = [line.split(None, 1) for line in out[1:-2]]
    assert [r[0] for r in rows] == ["failed", "not", "not", "claimed"]  # the finished job only with --all
    assert "constraints=hard gait=trot" in out[1] and out[1].endswith("CheckpointError: model_0.pt: truncated")
    assert "constraints=soft gait=pace" in out[2] and "constraints=hard gait=pace" in out[3]
    assert out[-2] == "  5 jobs: 1 finished, 1 failed, 1 claimed, 2 not started"
    # 3.9 jobs' work (the failed one keeps 0.9 of its 10 iterations) at the median 20 min, 2 at a time
    assert out[-1] == "  time left: about 0.7 h (3.9 jobs' work at 20 min a job, the median of 3 finished, 2 at a time)"
    assert main([str(tmp_path), "--all"]) == 0 and "finished" in capsys.readouterr().out.splitlines()[1]
    assert main([str(tmp_path), "--json"]) == 0
    states = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(states) == 5 and states[0]["state"] == "finished" and states[0]["checkpoint"] == 9


def test_the_time_left_is_unpriced_until_a_job_finishes_and_bad_input_is_one_line(tmp_path, capsys):
    assert summary([JobState("a", "not started")], [], 2)[1] == \
        "1.0 jobs' work left; no finished job's wall time recorded yet to price it"
    assert summary([JobState("a", "finished")], [60.0], 2)[1] == "nothing left to train"
    (tmp_path / "multirun.yaml").write_text("hydra: [unclosed\n")
    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {tmp_path / 'multirun.yaml'}: not a readable Hydra record") and err.count("\n") == 1
    assert main([str(tmp_path / "nowhere")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'nowhere'}: no such sweep directory\n"


def test_a_damaged_record_is_one_line_naming_its_file(tmp_path, capsys):
    (tmp_path / "multirun.yaml").write_text(MULTIRUN.format(root=tmp_path).replace("  job:\n", "  job: 3\n  was:\n"))
    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {tmp_path / 'multirun.yaml'}: hydra.overrides") and err.count("\n") == 1
    (tmp_path / "multirun.yaml").write_text("hydra: 3\n")
    assert main([str(tmp_path)]) == 2 and "hydra is not a mapping" in capsys.readouterr().err


@pytest.mark.slow
def test_a_reader_that_leaves_early_ends_the_command_quietly(tmp_path):
    import subprocess
    import sys

    for i in range(800):  # more lines than a pipe holds, so the command still writes when the reader leaves
        _job(tmp_path, f"seed={i}")
    p = subprocess.Popen([sys.executable, "-m", "gait_sweep", "status", str(tmp_path), "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert json.loads(p.stdout.readline())["state"] == "claimed"
    p.stdout.close()  # as `| head -1` does
    assert p.wait(timeout=120) == 0
    assert p.stderr.read() == ""


def test_a_run_directory_is_its_one_job_and_a_kept_policy_is_no_work_left(tmp_path, capsys):
    run = _job(tmp_path, "run", saved=(3,))
    assert main([str(run)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        f"{run}:", "  interrupted  resumes from model_3 of 10 iterations", "  1 job: 1 interrupted",
        "  0.6 jobs' work left; no finished job's wall time recorded yet to price it"]
    kept = _job(tmp_path / "report", "seed=0")
    (kept / "policy.json").write_text("{}")
    assert job_state(kept) == JobState("seed=0", "kept", None, 10) and job_state(kept).work_left == 0
