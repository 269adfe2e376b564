"""Sweeps that lose nothing: a SIGKILLed job resumes from its checkpoint when the same command runs
again, a finished one is skipped, a changed config is refused, a failing job is recorded while the
sweep goes on."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from mcap.reader import make_reader
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from gait_sweep.logs.mcap_log import PART_SUFFIX, read_mcap
from gait_sweep.run.status import sweep_states

ITERATIONS = 12


def _sweep_cmd(root: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "gait_sweep", "-m", "gait=trot,pace", "train=smoke",
            f"train.max_iterations={ITERATIONS}", "train.save_interval=3", "evaluate_after_training=false",
            f"hydra.sweep.dir={root}", *extra]


def _job(root: Path, gait: str) -> Path:
    return next(p for p in root.iterdir() if f"gait={gait}" in p.name)


def _steps(run_dir: Path, tag: str) -> list[int]:
    ea = EventAccumulator(str(run_dir), size_guidance={"scalars": 0})
    ea.Reload()
    return [e.step for e in ea.Scalars(tag)]


@pytest.mark.slow
def test_killed_job_resumes_finished_job_is_skipped(tmp_path):
    root = tmp_path / "sweep"
    p = subprocess.Popen(_sweep_cmd(root), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, start_new_session=True)
    deadline = time.time() + 300
    killed_at = None
    while time.time() < deadline:  # kill during the second job, once it has a checkpoint past model_0
        jobs = [d for d in root.glob("*gait=pace*")] if root.is_dir() else []
        if jobs and len(list(jobs[0].glob("model_*.pt"))) >= 2:
            os.killpg(p.pid, signal.SIGKILL)
            killed_at = sorted(int(c.stem.split("_")[1]) for c in jobs[0].glob("model_*.pt"))[-1]
            break
        time.sleep(0.2)
    p.wait(timeout=30)
    assert killed_at is not None, "the second job never reached its second checkpoint"
    trot, pace = _job(root, "trot"), _job(root, "pace")
    assert (trot / "done.json").is_file() and not (pace / "done.json").is_file()
    before = read_mcap(pace / ("train.mcap" + PART_SUFFIX))  # the killed run's log, unfinished
    assert not before.complete and before.message_count > 0
    trot_mtime = (trot / "done.json").stat().st_mtime
    # `gait-sweep status` reads the same from the directories and the sweep's multirun.yaml
    states = {s.name: s for s in sweep_states(root)}
    assert list(states) == [trot.name, pace.name] and states[trot.name].state == "finished"
    assert (states[pace.name].state, states[pace.name].checkpoint) == ("interrupted", killed_at)

    r = subprocess.run(_sweep_cmd(root), cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert [s.state for s in sweep_states(root)] == ["finished", "finished"]
    assert "already complete" in r.stdout and "resuming from model_" in r.stdout
    assert (trot / "done.json").stat().st_mtime == trot_mtime  # untouched
    assert (pace / "done.json").is_file()
    assert (pace / f"model_{ITERATIONS - 1}.pt").is_file()
    # TensorBoard: every iteration exactly once, across the killed and the resumed event files
    for tag in ("Loss/value", "Loss/learning_rate"):
        assert _steps(pace, tag) == list(range(ITERATIONS)), tag
    # the pre-kill MCAP is finalised whole (the mcap library's own reader opens it), and the resumed
    # segment starts where the checkpoint left off
    assert not (pace / ("train.mcap" + PART_SUFFIX)).exists()
    whole = read_mcap(pace / "train.mcap")
    assert whole.complete and whole.message_count == before.message_count
    assert "gait_sweep.recovered" in whole.metadata and "gait_sweep.training" in whole.metadata
    with open(pace / "train.mcap", "rb") as f:
        assert sum(1 for _ in make_reader(f).iter_messages()) == before.message_count
    resumed = list(pace.glob("train_from_*.mcap"))
    assert len(resumed) == 1 and read_mcap(resumed[0]).complete
    first = int(read_mcap(resumed[0]).metadata["gait_sweep.training"]["first_iteration"])
    assert 0 < first <= killed_at + 1


@pytest.mark.slow
def test_changed_config_for_the_same_directory_is_refused(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "gait_sweep", "train=smoke", "evaluate_after_training=false", f"hydra.run.dir={out}"]
    assert subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300).returncode == 0
    r = subprocess.run(cmd + ["reward.weights.torque=-1.0"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode != 0
    r = subprocess.run(cmd + ["reward.weights.joint_torque=-1.0"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 2 and "holds a run of another config" in r.stderr
    # the refused run left the directory's record of its config alone
    assert "joint_torque=-1.0" not in (out / ".hydra" / "overrides.yaml").read_text()
    assert "joint_torque: -1.0" not in (out / ".hydra" / "config.yaml").read_text()
    record = json.loads((out / "run.json").read_text())
    assert len(record["config_hash"]) == 16 and record["code_version"]
    r = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "already complete" in r.stdout


@pytest.mark.slow
def test_a_failing_job_is_recorded_and_the_sweep_goes_on(tmp_path):
    root = tmp_path / "sweep"
    # a truncated checkpoint in each job's directory: training resumes from it and refuses it
    for gait in ("trot", "pace"):
        (root / f"gait={gait},train=smoke").mkdir(parents=True)
        (root / f"gait={gait},train=smoke" / "model_0.pt").write_bytes(b"PK\x03\x04 truncated")
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", "gait=trot,pace", "train=smoke",
                        f"hydra.sweep.dir={root}"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 1, r.stderr[-3000:]  # the sweep went on, and says at its end that jobs failed
    assert "sweep ended with 2 failed" in r.stderr
    # each failure one line that names the checkpoint; the traceback only in failed.txt
    assert "Traceback" not in r.stderr
    for gait in ("trot", "pace"):
        ckpt = root / f"gait={gait},train=smoke" / "model_0.pt"
        assert any(line.startswith("error: CheckpointError: ") and str(ckpt) in line for line in r.stderr.splitlines())
    for gait in ("trot", "pace"):
        job = _job(root, gait)
        assert (job / "failed.txt").is_file() and not (job / "done.json").is_file()
        assert "Traceback" in (job / "failed.txt").read_text()
    states = sweep_states(root)
    assert [s.state for s in states] == ["failed", "failed"]
    assert all(s.detail.startswith("error: CheckpointError: ") and "model_0.pt" in s.detail for s in states)
    report = json.loads((root / "report" / "report.json").read_text())
    assert sum("failed:" in p for p in report["problems"]) == 2


def test_a_write_that_fails_midway_never_leaves_a_file_that_looks_complete(tmp_path, monkeypatch):
    """Disk full (or a kill) while writing eval.json: the old file stays whole, no new one appears."""
    from gait_sweep.run.rundir import write_json

    target = tmp_path / "eval.json"
    write_json(target, {"commands": [1, 2, 3]})
    real_write = Path.write_text

    def disk_full(self, data, *args, **kwargs):
        real_write(self, data[: len(data) // 2], *args, **kwargs)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_text", disk_full)
    with pytest.raises(OSError):
        write_json(target, {"commands": [4, 5, 6]})
    monkeypatch.undo()
    assert json.loads(target.read_text()) == {"commands": [1, 2, 3]}
    with pytest.raises(OSError):
        monkeypatch.setattr(Path, "write_text", disk_full)
        write_json(tmp_path / "new.json", {"x": 1})
    monkeypatch.undo()
    assert not (tmp_path / "new.json").exists()


@pytest.mark.slow
def test_config_hash_ignores_run_settings_and_switched_off_added_fields(compose):
    from gait_sweep.run.job import config_hash, not_hashed

    base = config_hash(compose([]))
    assert {"torch_threads", "env.nthread", "gait.label"} <= set(not_hashed())
    assert config_hash(compose(["torch_threads=1", "env.nthread=1", "analysis_report=false"])) == base
    # a torque-limit curriculum that is off computes what runs before the field computed
    assert config_hash(compose(["control.torque_limit.end_iteration=7"])) == base
    torque = config_hash(compose(["control=torque"]))
    assert torque != base
    assert config_hash(compose(["control=torque", "control.torque_limit.start_fraction=0.5"])) != torque
    assert config_hash(compose(["seed=1"])) != base
    # r_gg's tracking gate from iteration 0 (the default) is what every run before the field did
    assert config_hash(compose(["reward.constants.gait_gate_from_iteration=0"])) == base
    assert config_hash(compose(["reward.constants.gait_gate_from_iteration=300"])) != base
    assert config_hash(compose(["reward.constants.gait_gate_floor=0.0"])) == base
    assert config_hash(compose(["reward.constants.gait_gate_floor=0.25"])) != base
    assert config_hash(compose(["reward.constants.gait_gate_ramp_iterations=0"])) == base
    assert config_hash(compose(["reward.constants.gait_gate_ramp_iterations=150"])) != base
    assert config_hash(compose(["reward.constants.gait_error_sigma=0.0"])) == base
    assert config_hash(compose(["reward.constants.gait_error_sigma=0.25"])) != base
    assert config_hash(compose(["env.gait_slots=[]"])) == base
    assert config_hash(compose(["env.gait_slots=[none]"])) != base


def test_a_gait_set_hashes_as_before_its_adaptive_draw_existed(compose, monkeypatch):
    """gait.adaptive and gait.stages (on the set and on each member's record) switched off hash as absent, so the
    set's runs from before the field keep their hash; switched on, it is another config."""
    import json

    import gait_sweep.run.job as job

    cfg = compose(["gait=all"])
    now = job.config_hash(cfg)
    assert job.config_hash(compose(["gait=all", "gait.adaptive.floor=0.3"])) == now  # off: floor unused
    assert job.config_hash(compose(["gait=all", "gait.adaptive.goal=0.8"])) != now
    assert job.config_hash(compose(["gait=all", "gait.stages=[{from_iteration: 0, weights: [1,1,1,1,1,0]}]"])) != now
    before = json.loads(job.config_json(cfg))
    for record in (before["gait"], *before["gait"]["members"]):
        del record["adaptive"], record["stages"]
    monkeypatch.setattr(job, "config_json", lambda _: json.dumps(before))
    assert job.config_hash(cfg) == now


def test_commands_redrawn_within_episodes_hash_as_another_config_and_off_as_before(compose, monkeypatch):
    import json

    import gait_sweep.run.job as job

    cfg = compose([])
    now = job.config_hash(cfg)
    assert job.config_hash(compose(["env.command.resample_s=[4.0,8.0]"])) != now
    before = json.loads(job.config_json(cfg))
    del before["env"]["command"]["resample_s"]
    monkeypatch.setattr(job, "config_json", lambda _: json.dumps(before))
    assert job.config_hash(cfg) == now


@pytest.mark.slow
def test_a_refused_job_never_stops_the_sweep(tmp_path):
    """A job whose directory another process holds is refused and recorded; the jobs after it run, the
    report is built from what finished, and the sweep exits 1 naming the refused job."""
    from gait_sweep.run.rundir import RunLock

    root = tmp_path / "sweep"
    job = "eval.duration_s=0.3,seed={},train=smoke".format  # a job's directory: its overrides
    busy = root / job(1)
    busy.mkdir(parents=True)
    with RunLock(busy):
        r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", "seed=0,1,2", "train=smoke",
                            "eval.duration_s=0.3", f"hydra.sweep.dir={root}"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 1, r.stdout[-3000:]
    assert "in use by pid" in r.stderr and f"sweep ended with 1 refused ({job(1)})" in r.stderr
    assert (root / job(0) / "done.json").is_file() and (root / job(2) / "done.json").is_file()
    assert sorted(p.name for p in busy.iterdir()) == ["lock"]  # nothing of the held directory written
    ends = [json.loads(line) for line in (root / "progress.jsonl").read_text().splitlines()]
    assert sorted((e["job"], e["status"]) for e in ends) == [(job(0), "finished"), (job(1), "refused"),
                                                             (job(2), "finished")]
    assert (root / "report" / "report.json").is_file()


@pytest.mark.slow
@pytest.mark.skipif(torch.cuda.is_available(), reason="needs a machine without CUDA")
def test_a_device_this_machine_lacks_is_refused_before_any_directory(tmp_path):
    root = tmp_path / "sweep"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", "seed=0,1", "train=smoke", "device=cuda",
                        f"hydra.sweep.dir={root}"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "device: 'cuda', but this machine's torch sees no CUDA device" in r.stderr
    assert "Traceback" not in r.stderr and not [p for p in root.glob("*") if p.is_dir()]
    single = tmp_path / "single"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train=smoke", "device=gpu", f"hydra.run.dir={single}"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "device: cpu, cuda or cuda:N, got 'gpu'" in r.stderr and not single.exists()


@pytest.mark.slow
def test_a_complete_training_still_finalises_a_log_left_unfinished(compose, tmp_path, capsys):
    """A run whose training log failed to close (its train.mcap.part left behind) and whose training is
    complete: the rerun finalises the log before it says there is nothing to train."""
    from gait_sweep.logs.mcap_log import read_mcap
    from gait_sweep.run.train import train

    cfg = compose(["train=smoke", "train.log_envs=1"])
    train(cfg, tmp_path)
    (tmp_path / "train.mcap").rename(tmp_path / "train.mcap.part")
    train(cfg, tmp_path)
    out = capsys.readouterr().out
    assert "training already complete" in out and "finalised train.mcap" in out
    assert not (tmp_path / "train.mcap.part").exists() and read_mcap(tmp_path / "train.mcap").messages
