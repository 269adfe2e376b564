"""A job's kit: an unfinished job kept as its config record and last checkpoint, resumed on another
machine (another directory) by the same command; a finished one kept as its records, evaluation, export
and training log, skipped there by the same command."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gait_sweep.run.kit import finished, main, unfinished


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
        for name in FINISHED:
            (job / name).parent.mkdir(exist_ok=True)
            (job / name).write_text(name)
        _training_log(job)
        (job / "train.mcap").write_text("the training log: not kept")
        (job / "eval.mcap").write_text("eval.mcap")
        (job / "eval.mcap.part").write_text("an unfinished write: not kept")
    return job


def _training_log(job: Path) -> None:
    """Three iterations of a real TensorBoard log, and one evaluation point the curves leave out."""
    from torch.utils.tensorboard import SummaryWriter

    w = SummaryWriter(str(job))
    for i in range(3):
        w.add_scalar("Train/mean_reward", 10.0 * i, i)
    w.add_scalar("eval/success", 1.0, 2)
    w.close()


FINISHED = ["selection.json", "eval.json", "eval_speed_sweep.json", "export/policy.onnx", "export/policy.json",
            "export/policy.xml"]


RECORDS = [".hydra/config.yaml", ".hydra/overrides.yaml", "run.json"]


def _kept(out: Path, job: str) -> list[str]:
    return sorted(str(p.relative_to(out / job)) for p in (out / job).rglob("*") if p.is_file())


def test_a_kit_keeps_an_unfinished_jobs_last_checkpoint_and_a_finished_jobs_results(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    cut = _job(sweep, "gait=pace", [0, 50, 100])
    done = _job(sweep, "gait=trot", [0, 50], done=True)
    _job(sweep, "gait=canter", [])  # never reached a checkpoint: nothing to resume from
    assert unfinished(sweep) == [cut] and finished(sweep) == [done]
    out = tmp_path / "kit"
    for job in ("gait=pace", "gait=trot"):  # what an older kit left there
        (out / job).mkdir(parents=True)
        (out / job / "model_50.pt").write_bytes(b"an older kit")
    assert main([str(sweep), "--out", str(out), "--no-finished"]) == 0
    assert _kept(out, "gait=pace") == sorted([*RECORDS, "model_100.pt"])
    assert (out / "gait=pace" / "model_100.pt").read_bytes() == b"weights 100"
    assert _kept(out, "gait=trot") == ["model_50.pt"]
    assert f"kept {out / 'gait=pace' / 'model_100.pt'}" in capsys.readouterr().out
    assert main([str(sweep), "--out", str(out), "--events"]) == 0
    events = [p.name for p in done.glob("events.out.tfevents.*")]
    assert _kept(out, "gait=trot") == sorted([*RECORDS, "done.json", *FINISHED, *events])  # no checkpoint, no train.mcap
    assert main([str(sweep), "--out", str(out)]) == 0  # the curves alone, in place of the event files
    assert _kept(out, "gait=trot") == sorted([*RECORDS, "done.json", *FINISHED, "training.csv"])
    from analysis.load.trainlog import scalars

    assert scalars(out / "gait=trot")["Train/mean_reward"].tolist() == [0.0, 10.0, 20.0]
    assert "eval/success" not in scalars(out / "gait=trot")
    assert main([str(out), "--out", str(tmp_path / "kit2")]) == 0  # a kit of a kit keeps the curves
    assert scalars(tmp_path / "kit2" / "gait=trot")["Train/mean_reward"].tolist() == [0.0, 10.0, 20.0]
    assert main([str(out), "--out", str(tmp_path / "kit3"), "--events"]) == 0  # no event files: the curves stay
    assert scalars(tmp_path / "kit3" / "gait=trot")["Train/mean_reward"].tolist() == [0.0, 10.0, 20.0]
    assert main([str(sweep), "--out", str(out), "--events"]) == 0  # over the curves: no stale training.csv
    assert _kept(out, "gait=trot") == sorted([*RECORDS, "done.json", *FINISHED, *events])
    assert main([str(sweep), "--out", str(out), "--mcap"]) == 0
    assert _kept(out, "gait=trot") == sorted([*RECORDS, "done.json", *FINISHED, "training.csv", "eval.mcap"])
    assert (out / "gait=trot" / "export" / "policy.onnx").read_text() == "export/policy.onnx"
    assert main([str(sweep), "--out", str(out), "--checkpoint"]) == 0  # for train.extend_from elsewhere
    assert _kept(out, "gait=trot") == sorted([*RECORDS, "done.json", *FINISHED, "training.csv", "eval.mcap", "model_50.pt"])
    assert main([str(sweep), "--out", str(out)]) == 0
    assert "model_50.pt" not in _kept(out, "gait=trot")
    assert f"kept {out / 'gait=trot'} (finished)" in capsys.readouterr().out


def test_a_kit_of_nothing_to_keep_or_of_a_missing_source_says_so_in_one_line(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    _job(sweep, "gait=trot", [])
    assert main([str(sweep), "--out", str(tmp_path / "kit")]) == 0
    assert "no job with a checkpoint or done.json; nothing kept" in capsys.readouterr().out
    assert not (tmp_path / "kit").exists()
    (tmp_path / "afile").write_text("mine")
    assert main([str(sweep), "--out", str(tmp_path / "afile")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'afile'}: not a directory, so no kit can be kept there\n"
    assert (tmp_path / "afile").read_text() == "mine"
    assert main([str(tmp_path / "gone"), "--out", str(tmp_path / "kit")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'gone'}: no such run or sweep directory\n"
    broken = _job(tmp_path / "other", "gait=pace", [3])
    (broken / "run.json").unlink()
    assert main([str(tmp_path / "other"), "--out", str(tmp_path / "kit")]) == 2
    assert capsys.readouterr().err == (f"error: {broken / 'run.json'}: missing, so the job cannot be carried on elsewhere\n"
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
    assert "to carry on elsewhere" in captured.out


SWEEP_RECORD = """hydra:
  sweep: {dir: sweep, subdir: '${hydra.job.override_dirname}'}
  launcher: {n_jobs: 2}
  sweeper: {params: {gait: 'trot,pace,canter'}}
  overrides: {task: [seed=0]}
  job: {config: {override_dirname: {kv_sep: '=', item_sep: ',', exclude_keys: []}}}
  runtime: {cwd: /home/someone/gait_sweep, config_sources: [{path: /home/someone/gait_sweep/conf}]}
"""


def test_a_sweeps_kit_keeps_its_record_without_this_machines_paths_so_status_reads_the_kit(tmp_path, capsys):
    from gait_sweep.run import status

    sweep = tmp_path / "sweep"
    _job(sweep, "gait=trot,seed=0", [0, 50], done=True)
    _job(sweep, "gait=pace,seed=0", [50])
    (sweep / "multirun.yaml").write_text(SWEEP_RECORD)
    (sweep / "progress.jsonl").write_text('{"sweep_start": 1.0, "job": "gait=trot,seed=0", "status": "finished", '
                                          '"wall_s": 1200.0, "ended": 2.0}\n')
    out = tmp_path / "kit"
    assert main([str(sweep), "--out", str(out)]) == 0
    assert f"kept {out / 'multirun.yaml'}" in capsys.readouterr().out
    kept = (out / "multirun.yaml").read_text()
    assert "/home/someone" not in kept and "runtime" not in kept and "override_dirname" in kept
    assert (out / "progress.jsonl").read_text() == (sweep / "progress.jsonl").read_text()
    assert status.main([str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines[1:-2]] == ["interrupted", "not"]
    assert "gait=canter" in lines[2]
    # the config records name no max_iterations, so each job left is a whole job's work
    assert lines[-1].startswith("  time left: about 0.3 h (2.0 jobs' work at 20 min a job, the median of 1 finished")
    other = _job(tmp_path / "other", "gait=walk", [5])
    (other.parent / "progress.jsonl").write_text("")
    assert main([str(sweep), str(other.parent), "--out", str(tmp_path / "kit2")]) == 0
    said = capsys.readouterr().out
    assert "several sweeps' records" in said and not (tmp_path / "kit2" / "multirun.yaml").exists()
    (sweep / "multirun.yaml").write_text("hydra: [unclosed\n")
    assert main([str(sweep), "--out", str(tmp_path / "kit3")]) == 2  # the jobs are kept all the same
    err = capsys.readouterr().err
    assert err.startswith(f"error: {sweep / 'multirun.yaml'}: not kept (") and err.count("\n") == 1
    assert (tmp_path / "kit3" / "gait=pace,seed=0" / "model_50.pt").is_file()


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
    # finished, its kit carries it on to a third machine, where the same command skips it
    assert main([str(second), "--out", str(tmp_path / "kit_done")]) == 0
    third = tmp_path / "machine_c" / "job"
    shutil.copytree(tmp_path / "kit_done" / "job", third)
    assert not list(third.glob("model_*.pt"))
    r = train(third)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "already complete (done.json, same config): skipped" in r.stdout
