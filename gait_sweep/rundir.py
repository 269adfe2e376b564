"""A run directory's files, in one place: their names, the run's own config, checkpoints, and the
typed records of its evaluation and selection (gait_sweep.outcome), every write atomic.

    .hydra/config.yaml   the composed config (Hydra writes it)
    model_<it>.pt        checkpoints (rsl-rl)
    selection.json       the chosen checkpoint (gait_sweep.select)
    eval.json, eval.mcap the chosen checkpoint's evaluation and its per-step log
    run.json, done.json, failed.txt   the job's markers (gait_sweep.job)
"""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import OmegaConf

from gait_sweep.config import Config, ConfigError, validate
from gait_sweep.outcome import EvalResult, OutcomeError, Selection, from_json, to_json

CONFIG = Path(".hydra") / "config.yaml"
OVERRIDES = Path(".hydra") / "overrides.yaml"
SELECTION = "selection.json"
EVAL_JSON, EVAL_MCAP = "eval.json", "eval.mcap"
RUN_RECORD, DONE, FAILED = "run.json", "done.json", "failed.txt"


def write_text(path: Path, text: str) -> None:
    """Write via a temporary name and rename, so a killed process never leaves half a file."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    tmp.replace(path)


def write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(data, indent=2))


def read_json(path: Path) -> dict:
    """A JSON file's object; a malformed file raises OutcomeError naming it."""
    try:
        return json.loads(Path(path).read_text())
    except json.JSONDecodeError as exc:
        raise OutcomeError(f"{path}: not valid JSON ({exc})") from None


def load_run_config(run_dir: Path) -> Config:
    """The config a run was made with (its .hydra/config.yaml), checked like a fresh one."""
    path = Path(run_dir) / CONFIG
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a gait_sweep run directory (no .hydra/config.yaml)")
    merged = OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.load(path))
    try:
        return validate(merged)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def checkpoints(run_dir: Path) -> list[Path]:
    return sorted(Path(run_dir).glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))


def last_checkpoint(run_dir: Path) -> Path:
    found = checkpoints(run_dir)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model_*.pt checkpoint")
    return found[-1]


def write_eval(path: Path, result: EvalResult) -> None:
    write_json(path, to_json(result))


def read_eval(path: Path) -> EvalResult:
    return from_json(EvalResult, read_json(path), str(path))


def write_selection(run_dir: Path, selection: Selection) -> None:
    write_json(Path(run_dir) / SELECTION, to_json(selection))


def read_selection(run_dir: Path) -> Selection | None:
    path = Path(run_dir) / SELECTION
    return from_json(Selection, read_json(path), str(path)) if path.is_file() else None


def chosen_checkpoint(run_dir: Path) -> Path:
    """The checkpoint gait_sweep.select recorded for this run, else its last one."""
    selection = read_selection(run_dir)
    return Path(run_dir) / selection.chosen if selection is not None else last_checkpoint(run_dir)
