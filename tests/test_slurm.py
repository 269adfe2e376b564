"""A sweep through `hydra/launcher=slurm` on a real single-node SLURM (tests/slurm_cluster.py): one job
pre-empted through submitit's own path (SIGUSR2: checkpoint and requeue), the other requeued by the
scheduler (`scontrol requeue`: SIGTERM, then SIGKILL), both resumed from their last checkpoint, the
sweep finishing with every job complete and every TensorBoard step counted once."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from tests.slurm_cluster import ClusterUnavailable, start_cluster, stop_cluster

ITERATIONS = 100


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    root = tmp_path_factory.mktemp("slurm")
    try:
        env, pids = start_cluster(root)
    except (ClusterUnavailable, subprocess.SubprocessError, OSError) as exc:
        pytest.skip(f"no single-node SLURM here: {exc}")
    yield env
    stop_cluster(root, pids)


def _slurm(env: dict, *args: str) -> str:
    return subprocess.run(list(args), env=env, capture_output=True, text=True, timeout=30, check=True).stdout


def _array_task(env: dict, index: int) -> str | None:
    """The SLURM id of the sweep's array task `index` (jobs follow the sweep's order), once queued."""
    for line in _slurm(env, "squeue", "-h", "-r", "-o", "%i %T").splitlines():
        jid, state = line.split()
        if jid.endswith(f"_{index}"):
            return jid
    return None


def _wait_for(cond, timeout: float, what: str):
    deadline = time.time() + timeout
    while time.time() < deadline:
        got = cond()
        if got:
            return got
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _release(env: dict, jid: str) -> None:
    """SLURM holds a requeued job for two minutes before it may start again: let it start now."""
    _wait_for(lambda: "PENDING" in _slurm(env, "squeue", "-h", "-j", jid, "-o", "%T"), 60, f"{jid} pending again")
    _slurm(env, "scontrol", "update", f"JobId={jid}", "StartTime=now")


def _steps(run_dir: Path, tag: str) -> list[int]:
    ea = EventAccumulator(str(run_dir), size_guidance={"scalars": 0})
    ea.Reload()
    return [e.step for e in ea.Scalars(tag)]


@pytest.mark.slow
def test_a_sweep_survives_a_preemption_and_a_requeue_on_a_real_slurm(slurm, tmp_path):
    root = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "gait_sweep", "-m", "seed=0,1", "train=smoke", f"train.max_iterations={ITERATIONS}",
           "train.save_interval=5", "train.num_envs=64", "train.num_steps_per_env=24", "eval.duration_s=0.3",
           "eval.select.duration_s=0.2", "analysis_report=false", "hydra/launcher=slurm",
           "hydra.launcher.partition=debug", "hydra.launcher.gpus_per_node=0", "hydra.launcher.cpus_per_task=1",
           "hydra.launcher.mem_gb=2", "hydra.launcher.timeout_min=20", f"hydra.sweep.dir={root}"]
    sweep = subprocess.Popen(cmd, cwd=tmp_path, env=slurm, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        ids = {seed: _wait_for(lambda s=seed: _array_task(slurm, s), 120, f"array task {seed}") for seed in (0, 1)}
        jobs = {seed: _wait_for(lambda s=seed: next(iter(root.glob(f"*seed={s},*")), None), 120, f"seed {seed}'s run")
                for seed in (0, 1)}
        for seed in (0, 1):
            _wait_for(lambda s=seed: (jobs[s] / "model_10.pt").is_file(), 180, f"seed {seed}'s checkpoint 10")
        # seed 0: submitit's pre-emption path, SIGUSR2 (what SLURM sends ahead of a pre-emption or a time
        # limit); seed 1: the scheduler requeues it (SIGTERM, which submitit bypasses, then SIGKILL)
        _slurm(slurm, "scancel", "--signal=USR2", ids[0])
        _slurm(slurm, "scontrol", "requeue", ids[1])
        for seed in (0, 1):
            assert not (jobs[seed] / "done.json").exists(), f"seed {seed} finished before it was interrupted"
            _release(slurm, ids[seed])
        out, _ = sweep.communicate(timeout=420)
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert sweep.returncode == 0, out[-3000:]
    for seed, job in jobs.items():
        assert (job / "done.json").is_file() and (job / "eval.json").is_file(), seed
        for tag in ("Loss/value", "Loss/learning_rate"):
            assert _steps(job, tag) == list(range(ITERATIONS)), (seed, tag)
    logs = {seed: "".join(p.read_text() for p in (root / ".submitit").glob(f"{ids[seed]}/*.out")) for seed in (0, 1)}
    for seed in (0, 1):
        assert "resuming from model_" in logs[seed], logs[seed][-2000:]
    assert "this job is preempted" in "".join(
        p.read_text() for p in (root / ".submitit").glob(f"{ids[0]}/*.err"))
    ends = [json.loads(line) for line in (root / "progress.jsonl").read_text().splitlines()]
    assert {e["status"] for e in ends if e["job"] == jobs[0].name} == {"interrupted", "finished"}
