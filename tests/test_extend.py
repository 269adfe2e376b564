"""A run trained further from a shorter one (train.extend_from): the source's training is copied and
goes on from its last checkpoint, with the curriculum where it was; the source is untouched; a source
of another config is refused in one line naming the field, before the directory is claimed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from gait_sweep.config import ConfigError, compose_config
from gait_sweep.run.job import config_hash

SHORT = ["train=smoke", "gait=trot", "env.command.curriculum.enabled=true", "train.save_interval=2"]


def _run(*overrides: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gait_sweep", *SHORT, *overrides], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A finished 4-iteration run whose last checkpoint, like those written before checkpoints held the
    env's learning state, lacks it."""
    from gait_sweep.run.train import ENV_STATE

    root = tmp_path_factory.mktemp("extend")
    run = root / "short"
    proc = _run("train.max_iterations=4", f"hydra.run.dir={run}", cwd=root)
    assert proc.returncode == 0, proc.stderr[-2000:]
    saved = torch.load(run / "model_3.pt", weights_only=True)
    del saved["infos"][ENV_STATE]
    torch.save(saved, run / "model_3.pt")
    return run


def _scalars(run: Path, tag: str) -> dict[int, float]:
    ea = EventAccumulator(str(run), size_guidance={"scalars": 0})
    ea.Reload()
    return {e.step: e.value for e in ea.Scalars(tag)}


@pytest.mark.slow
def test_an_extended_run_goes_on_from_the_sources_last_checkpoint(source):
    from gait_sweep.run.train import ENV_STATE

    before = {p.name: p.stat().st_mtime for p in source.iterdir()}
    run = source.parent / "long"
    proc = _run("train.max_iterations=6", f"train.extend_from={source}", f"hydra.run.dir={run}", cwd=source.parent)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert f"extended from {source}" in proc.stdout and "resuming from model_3.pt: iterations 4..5" in proc.stdout
    assert {p.name: p.stat().st_mtime for p in source.iterdir()} == before  # the source as it was
    assert json.loads((run / "extended_from.json").read_text()) == {"source": str(source), "checkpoint": "model_3.pt",
                                                                     "iterations": 4}
    # the old checkpoint's curriculum top, from the source's log at its iteration
    state = torch.load(run / "model_3.pt", weights_only=True)["infos"][ENV_STATE]
    assert state["curriculum_vx_max"] == pytest.approx(_scalars(source, "Curriculum/vx_max")[3])
    assert torch.load(run / "model_5.pt", weights_only=True)["iter"] == 5
    assert sorted(_scalars(run, "Loss/value")) == list(range(6))  # every iteration once, the source's included
    assert (run / "done.json").is_file() and (run / "eval.json").is_file()
    # the same config as a run trained to 6 iterations from the start
    assert json.loads((run / "done.json").read_text())["config_hash"] == \
        config_hash(compose_config([*SHORT, "train.max_iterations=6"]))


@pytest.mark.slow
@pytest.mark.parametrize("overrides, message", [
    (["gait=pace", "train.max_iterations=6"], "is a run of another config than this one at its own budget"),
    (["train.max_iterations=4"], "trains 4 iterations; train.max_iterations (4) must be more to extend it"),
])
def test_a_source_of_another_config_is_one_line_and_claims_nothing(source, overrides, message):
    run = source.parent / "refused"
    proc = _run(*overrides, f"train.extend_from={source}", f"hydra.run.dir={run}", cwd=source.parent)
    assert proc.returncode == 2
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"config error: train.extend_from: {source}") and message in line
    assert not run.exists()


def test_a_source_that_is_no_run_is_refused_with_the_field_named(tmp_path):
    from gait_sweep.run.extend import read_source

    with pytest.raises(ConfigError, match=r"train.extend_from: .*: not a gait_sweep run directory"):
        read_source(compose_config([*SHORT, f"train.extend_from={tmp_path}"]))
    with pytest.raises(ConfigError, match="train.extend_from: .* so train.init_policy .* has nothing to start"):
        compose_config([*SHORT, f"train.extend_from={tmp_path}", f"train.init_policy={tmp_path}"])


def test_the_source_is_not_part_of_the_config_hash(tmp_path):
    assert config_hash(compose_config([*SHORT, f"train.extend_from={tmp_path}"])) == config_hash(compose_config(SHORT))


@pytest.mark.slow
def test_a_kits_finished_job_with_its_last_checkpoint_is_extended_elsewhere_and_acts_from_its_export(source, tmp_path):
    from analysis.load.trainlog import resume_points, scalars
    from gait_sweep.run.kit import main as kit
    from gait_sweep.run.rundir import kept_sidecar
    from gait_sweep.run.train import ENV_STATE

    assert kit([str(source), "--out", str(tmp_path / "kit"), "--checkpoint"]) == 0
    kept = tmp_path / "kit" / source.name
    assert [p.name for p in kept.glob("model_*.pt")] == ["model_3.pt"]
    # the checkpoints it was chosen among are gone: what evaluates it acts from its exported policy
    assert kept_sidecar(kept) == kept / "export" / "policy.json" and kept_sidecar(source) is None
    run = tmp_path / "long"
    proc = _run("train.max_iterations=6", f"train.extend_from={kept}", f"hydra.run.dir={run}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "resuming from model_3.pt: iterations 4..5" in proc.stdout
    loss, before = scalars(run)["Loss/value"], scalars(source)["Loss/value"]
    assert loss.index.tolist() == list(range(6)) and resume_points(run) == [4]
    assert loss[:4].to_numpy() == pytest.approx(before.to_numpy(), rel=1e-5)  # the kit's curves, then ours
    # the curriculum's top, from the kit's training.csv: the fixture's checkpoint does not hold it
    state = torch.load(run / "model_3.pt", weights_only=True)["infos"][ENV_STATE]
    assert state["curriculum_vx_max"] == pytest.approx(float(scalars(source)["Curriculum/vx_max"][3]), rel=1e-5)
