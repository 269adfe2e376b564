"""A job's kit: an unfinished job kept as its config record and last checkpoint, resumed on another
machine (another directory) by the same command."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gait_sweep.run.kit import main, unfinished


def _job(root: Path, name: str, saved: list[int], done: bool = False) -> Path:
    job = root / name
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "config.yaml").write_text("seed: 0\n")
    (job / ".hydra" / "overrides.yaml").write_text("- seed=0\n")
    (job / "run.json").write_text('{"config_hash": "0123456789abcdef"}')
    for it in saved:
        (job / f"model_{it}.pt").write_bytes(f"weights {it}".encode())
    if done:
        (job / "done.json").write_text('{"config_hash": "0123456789abcdef"}')
    return job


def test_a_kit_keeps_only_unfinished_jobs_and_their_last_checkpoint(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    cut = _job(sweep, "gait=pace", [0, 50, 100])
    _job(sweep, "gait=trot", [0, 50], done=True)
    _job(sweep, "gait=canter", [])  # never reached a checkpoint: nothing to resume from
    assert unfinished(sweep) == [cut]
    out = tmp_path / "kit"
    (out / "gait=pace").mkdir(parents=True)
    (out / "gait=pace" / "model_50.pt").write_bytes(b"an older kit")
    assert main([str(sweep), "--out", str(out)]) == 0
    kept = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert kept == ["gait=pace/.hydra/config.yaml", "gait=pace/.hydra/overrides.yaml", "gait=pace/model_100.pt",
                    "gait=pace/run.json"]
    assert (out / "gait=pace" / "model_100.pt").read_bytes() == b"weights 100"
    assert f"kept {out / 'gait=pace' / 'model_100.pt'}" in capsys.readouterr().out


def test_a_kit_of_nothing_unfinished_or_of_a_missing_source_says_so_in_one_line(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    _job(sweep, "gait=trot", [0], done=True)
    assert main([str(sweep), "--out", str(tmp_path / "kit")]) == 0
    assert "no unfinished job with a checkpoint; nothing kept" in capsys.readouterr().out
    assert not (tmp_path / "kit").exists()
    assert main([str(tmp_path / "gone"), "--out", str(tmp_path / "kit")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'gone'}: no such run or sweep directory\n"
    broken = _job(tmp_path / "other", "gait=pace", [3])
    (broken / "run.json").unlink()
    assert main([str(tmp_path / "other"), "--out", str(tmp_path / "kit")]) == 2
    assert capsys.readouterr().err == (f"error: {broken / 'run.json'}: missing, so the job cannot be resumed elsewhere\n"
                                       "error: 1 of 1 jobs not kept (see above)\n")


def test_a_damaged_job_costs_the_other_jobs_of_a_sweep_nothing(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    broken = _job(sweep, "gait=canter", [3])
    (broken / ".hydra" / "overrides.yaml").unlink()
    _job(sweep, "gait=pace", [50, 100])
    out = tmp_path / "kit"
    assert main([str(sweep), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert (out / "gait=pace" / "model_100.pt").read_bytes() == b"weights 100"
    assert not (out / "gait=canter").exists()
    assert f"error: {broken / '.hydra' / 'overrides.yaml'}: missing" in captured.err
    assert captured.err.endswith("error: 1 of 2 jobs not kept (see above)\n")
    assert "to resume elsewhere" in captured.out


@pytest.mark.slow
def test_a_kept_job_resumes_in_another_directory_from_its_checkpoint(tmp_path):
    def train(run_dir: Path) -> subprocess.CompletedProcess:
        cmd = [sys.executable, "-m", "gait_sweep", "train=smoke", "gait=trot", "train.max_iterations=4",
               "train.save_interval=2", "evaluate_after_training=false", f"hydra.run.dir={run_dir}"]
        return subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)

    first = tmp_path / "machine_a" / "job"
    assert train(first).returncode == 0
    # the state a job killed after its model_2 checkpoint leaves behind
    (first / "done.json").unlink()
    (first / "model_3.pt").unlink()
    assert main([str(first), "--out", str(tmp_path / "kit")]) == 0
    second = tmp_path / "machine_b" / "job"
    shutil.copytree(tmp_path / "kit" / "job", second)
    r = train(second)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "resuming from model_2.pt: iterations 3..3" in r.stdout
    assert (second / "model_3.pt").is_file() and (second / "done.json").is_file()
