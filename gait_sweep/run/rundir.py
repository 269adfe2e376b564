"""A run directory's files, in one place: their names, the run's own config, checkpoints, and the
typed records of its evaluation and selection (gait_sweep.run.outcome), every write atomic.

    .hydra/config.yaml   the composed config (Hydra writes it)
    model_<it>.pt        checkpoints (rsl-rl)
    selection.json       the chosen checkpoint (gait_sweep.run.selection)
    eval.json, eval.mcap the chosen checkpoint's evaluation and its per-step log
    run.json, done.json, failed.txt   the job's markers (gait_sweep.run.job)
    lock                 held while a process runs the job (RunLock)
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import os
import re
import time
from pathlib import Path
from typing import Sequence

from omegaconf import OmegaConf

from gait_sweep.config import Config, ConfigError, validate, with_former_defaults
from gait_sweep.run.outcome import EvalResult, OutcomeError, Selection, from_json, to_json

CONFIG = Path(".hydra") / "config.yaml"
OVERRIDES = Path(".hydra") / "overrides.yaml"
SELECTION = "selection.json"
EVAL_JSON, EVAL_MCAP = "eval.json", "eval.mcap"
# the chosen policy, exported (gait_sweep.policy.export) into RUN_DIR/export and a report's policies/<job>/
EXPORT_DIR = "export"
POLICY_ONNX, POLICY_XML, POLICY_SIDECAR = "policy.onnx", "policy.xml", "policy.json"
POLICY_FILES = (POLICY_ONNX, POLICY_SIDECAR, POLICY_XML)
RUN_RECORD, DONE, FAILED = "run.json", "done.json", "failed.txt"
TEACHERS_RECORD = "teachers.json"  # a distilled run's teachers (sidecar, hashes): gait_sweep.run.distill
INIT_RECORD = "init_policy.json"  # the exported policy a run's actor started from: gait_sweep.run.warmstart
LOCK = "lock"  # held by the process that runs the job (RunLock)
PROC_LOCKS = Path("/proc/locks")  # Linux: every lock held, with its holder's pid and the file's inode
HYDRA_DIR = Path(".hydra")
MULTIRUN = "multirun.yaml"  # a sweep directory's Hydra record: its overrides, sweeper and launcher


def write_text(path: Path, text: str) -> None:
    """Write via a temporary name and rename, so a killed process never leaves half a file."""
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    tmp.replace(path)


def write_json(path: Path, data: dict) -> None:
    write_text(path, json.dumps(data, indent=2))


TIMESTAMP = "%Y-%m-%dT%H:%M:%S"  # local time, as run.json's "started" and done.json's "finished" hold it


def timestamp(at: float | None = None) -> str:
    """`at` (unix time; default now) in TIMESTAMP's format."""
    return time.strftime(TIMESTAMP, time.localtime(at))


def parse_timestamp(text: str) -> float:
    """A TIMESTAMP string back as unix time."""
    return time.mktime(time.strptime(text, TIMESTAMP))


def evaluation_stem(checkpoint: Path | None = None, duration: float | None = None,
                    overrides: Sequence[str] = ()) -> str:
    """The file stem of an evaluation's results: "eval" for the run's official one (its chosen checkpoint,
    its own duration and eval settings), else eval_<what differs>: the checkpoint's name, a duration
    other than the run's, each override (eval=<preset> as the preset's name, gait=<name> as gait_<name>,
    eval.<field>=<value> as <field>=<value>). E.g. eval_model_300, eval_3s, eval_speed_sweep, eval_gait_bound."""
    parts = [Path(checkpoint).stem] if checkpoint is not None else []
    if duration is not None:
        parts.append(f"{duration:g}s")
    for o in overrides:
        key, _, value = o.partition("=")
        parts.append(value if key == "eval" else f"gait_{value}" if key == "gait" else f"{key[5:]}={value}")
    return "_".join(["eval", *(re.sub(r"[^A-Za-z0-9_.=,-]+", "", p) for p in parts)])


def read_json(path: Path) -> dict:
    """A JSON file's object; a malformed file raises OutcomeError naming it."""
    try:
        return json.loads(Path(path).read_text())
    except json.JSONDecodeError as exc:
        raise OutcomeError(f"{path}: not valid JSON ({exc})") from None


def run_dirs(root: Path) -> list[Path]:
    """The run directories under `root`: root itself if it is a run, else its job directories (a sweep)."""
    root = Path(root)
    if (root / CONFIG).is_file():
        return [root]
    return sorted(p.parent.parent for p in root.glob(f"*/{CONFIG}"))


def load_run_config(run_dir: Path) -> Config:
    """The config a run was made with (its .hydra/config.yaml), checked like a fresh one."""
    path = Path(run_dir) / CONFIG
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a gait_sweep run directory (no .hydra/config.yaml)")
    merged = OmegaConf.merge(OmegaConf.structured(Config), with_former_defaults(OmegaConf.load(path)))
    try:
        return validate(merged)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def checkpoints(run_dir: Path) -> list[Path]:
    return sorted(Path(run_dir).glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))


def kept_sidecar(folder: Path) -> Path | None:
    """The exported policy of a job kept without the checkpoints it was chosen from: a committed grid job
    or student (its policy.json beside its results) or a kit's finished job (in its export/, perhaps with
    its last checkpoint for train.extend_from); None for any other folder. Whatever acts from such a job
    acts from its policy.onnx."""
    found = [p for p in (Path(folder) / POLICY_SIDECAR, Path(folder) / EXPORT_DIR / POLICY_SIDECAR) if p.is_file()]
    if not found or (checkpoints(folder) and not _pruned(Path(folder))):
        return None
    return found[0]


def _pruned(run_dir: Path) -> bool:
    """A finished job that lacks a checkpoint its selection scored."""
    if not (run_dir / DONE).is_file():
        return False
    try:
        selection = read_selection(run_dir)
    except (OSError, OutcomeError):
        return False
    return selection is not None and any(not (run_dir / c.checkpoint).is_file() for c in selection.scored)


def kept_policy(folder: Path) -> bool:
    return kept_sidecar(folder) is not None


def last_checkpoint(run_dir: Path) -> Path:
    found = checkpoints(run_dir)
    if not found:
        raise FileNotFoundError(f"{run_dir}: no model_*.pt checkpoint")
    return found[-1]


def write_eval(path: Path, result: EvalResult) -> None:
    """The evaluation as JSON, its policy named relative to the record's own folder: the record can be
    committed or copied beside its policy without carrying a path of the machine that made it."""
    policy = Path(os.path.relpath(Path(result.checkpoint).absolute(), Path(path).absolute().parent)).as_posix()
    write_json(path, to_json(dataclasses.replace(result, checkpoint=policy)))


def read_eval(path: Path) -> EvalResult:
    return from_json(EvalResult, read_json(path), str(path))


def write_selection(run_dir: Path, selection: Selection) -> None:
    write_json(Path(run_dir) / SELECTION, to_json(selection))


def read_selection(run_dir: Path) -> Selection | None:
    path = Path(run_dir) / SELECTION
    return from_json(Selection, read_json(path), str(path)) if path.is_file() else None


def chosen_checkpoint(run_dir: Path) -> Path:
    """The checkpoint gait_sweep.run.selection recorded for this run, else its last one. A selection that does
    not belong to the run (another config's, or naming a checkpoint the directory lacks) is refused,
    the file and field named: evaluating it would measure the wrong policy."""
    run_dir = Path(run_dir)
    selection = read_selection(run_dir)
    if selection is None:
        return last_checkpoint(run_dir)
    path, redo = run_dir / SELECTION, f"rerun `gait-sweep select {run_dir}`"
    if Path(selection.chosen).name != selection.chosen or not (run_dir / selection.chosen).is_file():
        raise OutcomeError(f"{path}: chosen: {selection.chosen!r} is not a checkpoint of this run directory; {redo}")
    record = run_dir / RUN_RECORD
    made_for = read_json(record).get("config_hash") if selection.config_hash and record.is_file() else None
    if made_for and made_for != selection.config_hash:
        raise OutcomeError(f"{path}: config_hash: made for config {selection.config_hash}, but the run directory "
                           f"holds config {made_for} ({record}); {redo}")
    return run_dir / selection.chosen


class RunDirBusy(RuntimeError):
    """Another live process holds the run directory."""


class RunLock:
    """An exclusive lock on a run directory for the life of one job (flock on RUN_DIR/lock). The OS drops
    it when the holding process ends, however it ends, so a killed job's directory is free at once; the
    file keeps the last holder's pid and start time for the refusal message."""

    def __init__(self, run_dir: Path):
        self.path = Path(run_dir) / LOCK
        self._file = None

    def __enter__(self) -> "RunLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        f = open(self.path, "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            f.close()
            raise RunDirBusy(f"{self.path.parent}: in use by {holder}; wait for it to finish or stop it") from None
        f.seek(0)
        f.truncate()
        f.write(f"pid {os.getpid()} since {timestamp()}\n")
        f.flush()
        self._file = f
        return self

    def __exit__(self, *exc) -> None:
        if self._file is not None:
            self._file.close()  # closing the descriptor releases the flock
            self._file = None


def lock_holder(run_dir: Path) -> int | None:
    """The pid holding run_dir's lock (RunLock), None when nobody does. Linux's /proc/locks is read,
    which takes nothing; elsewhere the lock is tried for an instant, shared, and let go."""
    path = Path(run_dir) / LOCK
    try:
        st = path.stat()
    except OSError:
        return None
    try:
        lines = PROC_LOCKS.read_text().splitlines()
    except OSError:
        return _probe(path)
    for line in lines:
        fields = line.split()
        if "->" in fields or len(fields) < 6 or fields[1] != "FLOCK":
            continue  # a waiter's line, or another kind of lock
        major, minor, inode = fields[5].split(":")
        if int(inode) == st.st_ino and os.makedev(int(major, 16), int(minor, 16)) == st.st_dev:
            return int(fields[4])
    return None


def _probe(path: Path) -> int | None:
    with open(path) as f:
        try:
            fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            words = f.read().split()  # "pid N since ...", written by the holder
            return int(words[1]) if len(words) > 1 and words[0] == "pid" and words[1].isdigit() else -1
        fcntl.flock(f, fcntl.LOCK_UN)
    return None
