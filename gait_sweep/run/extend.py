"""A run trained further from a shorter one (train.extend_from): the same config at a larger
train.max_iterations, without training the shared iterations again.

The source run directory's checkpoints, TensorBoard events and training logs are copied into the new
run directory, and training resumes from the last checkpoint as a killed run does (gait_sweep.run.train):
weights, optimiser and iteration count go on, and so does the env's learning state (the speed
curriculum's top, the adaptive draw's running match), read from the checkpoint or, in one written
before checkpoints held it, the curriculum's top from the source's TensorBoard log at that iteration.
What a run computes does not read max_iterations (a pace trained for 650 and for 975 iterations logged
the same numbers at iteration 100), so a run extended from 650 to 975 iterations is the 975-iteration
run up to iteration 649, then differs from it only as any resumed run does: its envs start afresh.
The source may be a kit's finished job kept with its last checkpoint (`gait-sweep kit --checkpoint`):
its training.csv comes along, and the run's curves read it up to where its own event files begin.
The source is left as it was; RUN_DIR/extended_from.json records it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import torch

from gait_sweep.config import Config, ConfigError

KEY = "train.extend_from"
RECORD = "extended_from.json"
CURRICULUM_TAG = "Curriculum/vx_max"


@dataclass(frozen=True)
class Source:
    run_dir: Path
    config: Config
    checkpoints: list[Path]  # in iteration order


def read_source(cfg: Config) -> Source:
    """The run of train.extend_from, checked against this one: the same config but for a smaller
    train.max_iterations, with checkpoints; a ConfigError names train.extend_from and what differs."""
    from gait_sweep.run.job import config_hash
    from gait_sweep.run.rundir import checkpoints, load_run_config

    src = Path(cfg.train.extend_from)
    try:
        scfg = load_run_config(src)
    except (FileNotFoundError, ConfigError) as exc:
        raise ConfigError(f"{KEY}: {exc}") from None
    if scfg.train.max_iterations >= cfg.train.max_iterations:
        raise ConfigError(f"{KEY}: {src} trains {scfg.train.max_iterations} iterations; train.max_iterations "
                          f"({cfg.train.max_iterations}) must be more to extend it")
    at_ours = dataclasses.replace(scfg, train=dataclasses.replace(scfg.train, max_iterations=cfg.train.max_iterations,
                                                                  extend_from=cfg.train.extend_from))
    if config_hash(at_ours) != config_hash(cfg):
        raise ConfigError(f"{KEY}: {src} is a run of another config than this one at its own budget "
                          f"(hash {config_hash(at_ours)} at train.max_iterations={cfg.train.max_iterations}, this "
                          f"one {config_hash(cfg)}): only train.max_iterations may differ")
    found = checkpoints(src)
    if not found:
        raise ConfigError(f"{KEY}: {src} holds no model_*.pt checkpoint")
    return Source(src, scfg, found)


def copy_source(source: Source, run_dir: Path) -> None:
    """The source's training into run_dir (checkpoints last, each whole or not at all, so that a copy
    cut short leaves a run that resumes from an earlier checkpoint), then its record."""
    from analysis.load.trainlog import TRAINING_CSV
    from gait_sweep.run.rundir import write_text

    logs = [p for p in sorted(source.run_dir.glob("events.out.tfevents.*")) if not p.name.endswith(".summary")]
    logs += sorted(source.run_dir.glob("train*.mcap"))
    logs += [p for p in [source.run_dir / TRAINING_CSV] if p.is_file()]  # a kit's job: its curves, read before ours
    curriculum = _curriculum_log(source)
    gaits = len(source.config.gait.members) if source.config.gait.is_set else 1
    for path in (*logs, *source.checkpoints):
        tmp = run_dir / (path.name + ".part")
        shutil.copy2(path, tmp)
        if path in source.checkpoints:
            _fill_learning_state(tmp, curriculum, gaits)
        os.replace(tmp, run_dir / path.name)
    last = source.checkpoints[-1]
    write_text(run_dir / RECORD, json.dumps({"source": str(source.run_dir), "checkpoint": last.name,
                                             "iterations": source.config.train.max_iterations}, indent=2))


def _curriculum_log(source: Source) -> dict[int, float]:
    """The source's curriculum top by iteration, from its TensorBoard events ({} without a curriculum)."""
    if not source.config.env.command.curriculum.enabled:
        return {}
    from analysis.load.trainlog import scalars

    top = scalars(source.run_dir).get(CURRICULUM_TAG)
    return {} if top is None else {int(it): float(v) for it, v in top.items()}


def _fill_learning_state(checkpoint: Path, curriculum: dict[int, float], gaits: int) -> None:
    """A checkpoint written before checkpoints held the env's learning state gets the curriculum's top
    at its iteration from the log (the adaptive draw's running match is not logged: it starts again)."""
    from gait_sweep.run.train import ENV_STATE

    saved = torch.load(checkpoint, weights_only=True)
    infos = saved.get("infos") or {}
    if ENV_STATE in infos or not curriculum:
        return
    at = max((it for it in curriculum if it <= saved["iter"]), default=None)
    if at is None:
        return
    infos[ENV_STATE] = {"curriculum_vx_max": float(curriculum[at]), "gait_running_match": [math.nan] * gaits}
    saved["infos"] = infos
    torch.save(saved, checkpoint)
