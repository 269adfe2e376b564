"""One job's life in its run directory: claim it for a config, skip it when done, record a failure.

    run.json     written at the first start: config hash, code version, start time
    done.json    written when train + select + evaluate finished: the same plus the finish time
    failed.txt   written when the job raised: the traceback (the sweep's other jobs go on)

Re-running a sweep command therefore skips finished jobs (done.json with the same config hash),
resumes interrupted ones from their last checkpoint (gait_sweep.train.train), and refuses a run
directory that holds another config's run instead of mixing the two.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import time
import traceback
from pathlib import Path

from gait_sweep.config import Config, ConfigError, config_json

RUN_RECORD, DONE, FAILED = "run.json", "done.json", "failed.txt"
# settings that change how fast a run goes or what it prints, not what it computes (each env's
# physics is independent of the rollout pool's thread count)
_NOT_HASHED = ("torch_threads", "evaluate_after_training", "analysis_report", "env.nthread")


def config_hash(cfg: Config) -> str:
    data = json.loads(config_json(cfg))
    for key in _NOT_HASHED:
        *parents, leaf = key.split(".")
        node = data
        for p in parents:
            node = node.get(p, {})
        node.pop(leaf, None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def code_version() -> str:
    """The package version and, in a git checkout, the commit (with +dirty for local changes)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("gait-sweep")
    except PackageNotFoundError:
        v = "unknown"
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", ""
    return f"{v}+{commit}{'.dirty' if dirty else ''}" if commit else v


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    tmp.replace(path)


def claim(run_dir: Path, cfg: Config) -> bool:
    """Check the run directory against this config; False if the job is already done (skip it).

    Raises ConfigError if the directory holds a run of another config."""
    run_dir.mkdir(parents=True, exist_ok=True)
    h = config_hash(cfg)
    record = run_dir / RUN_RECORD
    if record.is_file():
        old = json.loads(record.read_text())
        if old.get("config_hash") != h:
            raise ConfigError(f"{run_dir}: holds a run of another config (hash {old.get('config_hash')}, this "
                              f"one {h}); use another hydra.run.dir / hydra.sweep.dir, or delete that directory")
        if (run_dir / DONE).is_file():
            return False
    else:
        _write(record, json.dumps({"config_hash": h, "code_version": code_version(),
                                   "started": time.strftime("%Y-%m-%dT%H:%M:%S")}, indent=2))
    (run_dir / FAILED).unlink(missing_ok=True)  # a new attempt
    return True


def mark_done(run_dir: Path, cfg: Config, summary: dict | None = None) -> None:
    _write(run_dir / DONE, json.dumps({"config_hash": config_hash(cfg), "code_version": code_version(),
                                       "finished": time.strftime("%Y-%m-%dT%H:%M:%S"), **(summary or {})}, indent=2))


def mark_failed(run_dir: Path) -> str:
    text = traceback.format_exc()
    _write(run_dir / FAILED, text)
    return text
