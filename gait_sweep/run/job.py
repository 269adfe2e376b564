"""One job's life in its run directory: claim it for a config, skip it when done, record a failure.

    run.json     written at the first start: config hash, code version, start time
    done.json    written when train + select + evaluate finished: the same plus the finish time
    failed.txt   written when the job raised: the traceback (the sweep's other jobs go on)

Re-running a sweep command therefore skips finished jobs (done.json with the same config hash),
resumes interrupted ones from their last checkpoint (gait_sweep.run.train.train), and refuses a run
directory that holds another config's run instead of mixing the two.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import traceback
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from gait_sweep.config import CONF_DIR, Config, ConfigError, config_json
from gait_sweep.run.rundir import DONE, FAILED, HYDRA_DIR, RUN_RECORD, timestamp, write_text

# Fields added after runs existed, each with the test that it is switched off: off, a run computes
# what it computed before the field existed, so the field is hashed as absent and old run directories
# stay resumable; switched on, it is hashed and the run is another config.
ADDED_FIELDS = {"control.torque_limit": lambda v: v["start_fraction"] >= 1.0, "eval.speeds": lambda v: v is None,
                "eval.physics_timestep": lambda v: v is None, "eval.standstill_first": lambda v: v is False,
                "ppo.mixed_precision": lambda v: v is False, "ppo.compile_mode": lambda v: v is None,
                "gait.gaits": lambda v: not v, "gait.weights": lambda v: not v, "gait.members": lambda v: not v,
                "gait.adaptive": lambda v: v["goal"] == 0.0, "gait.members.*.adaptive": lambda v: v["goal"] == 0.0,
                "gait.stages": lambda v: not v, "gait.members.*.stages": lambda v: not v,
                "env.command.resample_s": lambda v: not v, "env.backend": lambda v: v == "mujoco",
                "env.gait_slots": lambda v: not v,
                "reward.constants.gait_gate_from_iteration": lambda v: v == 0,
                "reward.constants.gait_gate_floor": lambda v: v == 0.0,
                "reward.constants.gait_gate_ramp_iterations": lambda v: v == 0,
                "reward.constants.gait_error_sigma": lambda v: v == 0.0,
                "reward.constants.gait_error_form": lambda v: v == "set",
                "reward.constants.gait_overlap_after_s": lambda v: v == 0.0,
                "reward.weights.swing_height": lambda v: v == 0.0,
                "reward.weights.stray_touchdown": lambda v: v == 0.0,
                "control.prior.swing_flexion": lambda v: v == 0.0,
                "env.command.curriculum.gait_threshold": lambda v: v == 0.0,
                "reward.constants.swing_height_target": lambda v: v == 0.08,
                "reward.constants.swing_height_sigma": lambda v: v == 0.01,
                "ppo.actor_experts": lambda v: v == 0, "ppo.actor_gate_hidden_dims": lambda v: v == [64],
                "ppo.actor_heads": lambda v: v is False,
                "train.algorithm": lambda v: v == "ppo", "train.init_policy": lambda v: not v,
                "train.distill": lambda v: not v["teachers"]}


def not_hashed() -> tuple[str, ...]:
    """The settings that change how a job runs or prints, not what it computes (thread counts, what
    runs after training, display labels): conf/config.yaml's override_dirname.exclude_keys, the one
    list that also keeps them out of multirun directory names (a group name there is not a field)."""
    keys = OmegaConf.load(CONF_DIR / "config.yaml").hydra.job.config.override_dirname.exclude_keys
    return tuple(k for k in keys if k != "experiment")


def _pop(data: dict, key: str) -> list[tuple[dict, Any]]:
    """Remove a dotted key from the config's JSON wherever it is (`*` = every element of a list);
    returns (parent dict, value) for each place it was."""
    *parents, leaf = key.split(".")
    nodes = [data]
    for part in parents:
        if part == "*":
            nodes = [item for node in nodes if isinstance(node, list) for item in node]
        else:
            nodes = [node[part] for node in nodes if isinstance(node, dict) and part in node]
    return [(node, node.pop(leaf)) for node in nodes if isinstance(node, dict) and leaf in node]


def config_hash(cfg: Config) -> str:
    data = json.loads(config_json(cfg))
    for key in not_hashed():
        _pop(data, key)
    # deepest first, so that a field inside another added field is settled before its container moves
    for key in sorted(ADDED_FIELDS, key=lambda k: -k.count(".")):
        for parent, value in _pop(data, key):
            if ADDED_FIELDS[key](value):
                continue
            if "*" in key:  # a field inside a list's elements stays in its element
                parent[key.rsplit(".", 1)[-1]] = value
            else:  # hashed under its dotted key at the top, as it always was
                data[key] = value
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def code_version() -> str:
    """The package version and, in a git checkout, the commit (with +dirty for local changes)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("gait-sweep")
    except PackageNotFoundError:
        v = "unknown"
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "", ""
    return f"{v}+{commit}{'.dirty' if dirty else ''}" if commit else v


def _differences(run_dir: Path, cfg: Config, most: int = 4) -> str:
    """'; the stored run has eval.num_envs=1 ...': the stored config's values where this one's differ, as
    the overrides that would resume it (the directory's .hydra/config.yaml, read as it ran); '' if none
    differ or it is unreadable."""
    from gait_sweep.run.rundir import load_run_config

    try:
        stored = json.loads(config_json(load_run_config(run_dir)))
    except (ConfigError, OSError, ValueError):
        return ""
    now = json.loads(config_json(cfg))
    skip = set(not_hashed())

    def flat(d: dict, prefix: str = "") -> dict:
        out = {}
        for k, v in d.items():
            key = f"{prefix}{k}"
            out.update(flat(v, key + ".") if isinstance(v, dict) else {key: v})
        return out

    a, b = flat(stored), flat(now)
    diff = [f"{k}={json.dumps(a.get(k))}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k) and k not in skip]
    if not diff:
        return ""
    more = f" and {len(diff) - most} more" if len(diff) > most else ""
    return "; the stored run has " + " ".join(diff[:most]) + more


def claim(run_dir: Path, cfg: Config) -> bool:
    """Check the run directory against this config; False if the job is already done (skip it).

    Raises ConfigError if the directory holds a run of another config."""
    run_dir.mkdir(parents=True, exist_ok=True)
    h = config_hash(cfg)
    record = run_dir / RUN_RECORD
    if record.is_file():
        old = _record(record)
        if old is None:
            raise ConfigError(f"{record}: not a valid run record (a JSON object with a config_hash); the directory's "
                              "run cannot be matched to a config: delete run.json to start it afresh, or use another "
                              "hydra.run.dir / hydra.sweep.dir")
        if old.get("config_hash") != h:
            raise ConfigError(f"{run_dir}: holds a run of another config (hash {old.get('config_hash')}, this "
                              f"one {h}{_differences(run_dir, cfg)}); use another hydra.run.dir / hydra.sweep.dir, "
                              "or delete that directory")
        why_not = incomplete(run_dir, cfg, h)
        if why_not is None:
            return False
        if (run_dir / DONE).is_file():
            print(f"{run_dir}: {why_not}: the job runs again (training resumes from its last checkpoint)", flush=True)
            (run_dir / DONE).unlink()
    else:
        write_text(record, json.dumps({"config_hash": h, "code_version": code_version(),
                                   "started": timestamp()}, indent=2))
    (run_dir / FAILED).unlink(missing_ok=True)  # a new attempt
    return True


def _record(path: Path) -> dict | None:
    """A run.json or done.json as a dict with a config_hash; None if it is not one (truncated, edited)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("config_hash"), str) else None


def incomplete(run_dir: Path, cfg: Config, h: str | None = None) -> str | None:
    """Why the job in run_dir is not complete for cfg, or None if it is: done.json read and of this
    config, and (when the job evaluates) an eval.json that reads as an evaluation."""
    from gait_sweep.run.outcome import OutcomeError
    from gait_sweep.run.rundir import EVAL_JSON, read_eval

    done = run_dir / DONE
    if not done.is_file():
        return "no done.json"
    rec = _record(done)
    if rec is None:
        return f"{done} is not a valid record"
    if rec["config_hash"] != (h or config_hash(cfg)):
        return f"{done} names another config (hash {rec['config_hash']})"
    if cfg.evaluate_after_training:
        try:
            read_eval(run_dir / EVAL_JSON)
        except FileNotFoundError:
            return f"done.json, but no {EVAL_JSON}"
        except (OutcomeError, OSError) as exc:
            return f"{EVAL_JSON} unreadable ({exc})"
    return None


def mark_done(run_dir: Path, cfg: Config, summary: dict | None = None) -> None:
    write_text(run_dir / DONE, json.dumps({"config_hash": config_hash(cfg), "code_version": code_version(),
                                       "finished": timestamp(), **(summary or {})}, indent=2))


def mark_failed(run_dir: Path) -> str | None:
    """Record the exception being handled in RUN_DIR/failed.txt, its traceback then its cause's one line
    (what `gait-sweep status` shows); None when it is recorded there, else (the directory read-only, the
    disk full) that text, with why it is not recorded at its end, and no half-written file is left."""
    text = traceback.format_exc() + f"error: {failure_cause()}\n"
    try:
        write_text(run_dir / FAILED, text)
    except OSError as exc:
        (run_dir / (FAILED + ".part")).unlink(missing_ok=True)
        return text + f"(not recorded in {run_dir / FAILED}: {exc.strerror or exc})\n"
    return None


def failure_cause() -> str:
    """The exception being handled, in one line: its first cause, or the first I/O error in its chain
    with the file it could not write, so a read-only directory or a full disk reads as such."""
    import sys

    chain = []
    exc = sys.exc_info()[1]
    while exc is not None and exc not in chain:
        chain.append(exc)
        # `raise ... from None` says the context is not the cause (a CheckpointError names its file)
        exc = exc.__cause__ or (None if exc.__suppress_context__ else exc.__context__)
    # the first failure, unless an I/O error with an errno is in the chain: that one says why (a full
    # disk's "iostream error" from torch is followed by the OSError of the next writer)
    exc = next((e for e in reversed(chain) if isinstance(e, OSError) and e.errno), chain[-1] if chain else None)
    if isinstance(exc, OSError):
        return f"{exc.strerror or type(exc).__name__}: {exc.filename or ''}".rstrip(": ")
    return f"{type(exc).__name__}: {exc}" if exc is not None else ""


def write_hydra_record(run_dir: Path, task_cfg, hydra_cfg) -> None:
    """RUN_DIR/.hydra/{config,hydra,overrides}.yaml, as Hydra itself would write them; Hydra's own
    writing is off (hydra.output_subdir: null in conf/config.yaml) because it comes before the claim,
    and a refused run must leave the directory's record of its config alone."""
    out = run_dir / HYDRA_DIR
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "config.yaml", OmegaConf.to_yaml(task_cfg))
    write_text(out / "hydra.yaml", OmegaConf.to_yaml(OmegaConf.create({"hydra": hydra_cfg})))
    write_text(out / "overrides.yaml", OmegaConf.to_yaml(OmegaConf.create(list(hydra_cfg.overrides.task))))
