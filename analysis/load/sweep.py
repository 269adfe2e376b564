"""Finding a sweep's jobs on disk: what was asked for, what ran, what is missing and why.

A sweep directory is what `python -m gait_sweep -m ...` leaves under hydra.sweep.dir: multirun.yaml
(the sweep's overrides) and one directory per job with .hydra/config.yaml, overrides.yaml and the
job's outputs (eval.json, eval.mcap, TensorBoard event files). A single run directory counts as a
sweep of one job. Everything is read with safe YAML/JSON loaders; nothing is executed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from hydra.errors import HydraException

from analysis.load.paper import ACTIONS, GAIT_LABELS, MODES
from gait_sweep.config import CONF_DIR, STUDIES_CONF_DIR, STUDIES_SEARCHPATH, Config, ConfigError, compose_config
from gait_sweep.logs.mcap_log import McapContents, read_mcap
from gait_sweep.run import rundir
from gait_sweep.run.job import not_hashed
from gait_sweep.run.outcome import EvalResult, OutcomeError
from gait_sweep.run.sweepcheck import sweep_overrides


def mode_order(modes) -> list[str]:
    """Soft, hard (the paper's Tables 2, 3), then any other constraint set by name."""
    known = list(MODES)
    return sorted(set(modes), key=lambda m: (known.index(m) if m in known else len(known), m))


@dataclass(frozen=True)
class Setting:
    """What one table (and one figure panel) holds: a constraint mode under one action space."""

    mode: str  # constraints group name: soft, hard, ...
    action: str  # control.mode: pd or torque

    @property
    def title(self) -> str:
        return f"{MODES.get(self.mode, f'constraints={self.mode}')}, {ACTIONS.get(self.action, self.action)}"

    @property
    def caption(self) -> str:
        return f"{self.mode} constraints, {ACTIONS.get(self.action, self.action)}"

    @property
    def slug(self) -> str:  # for file names
        return f"{self.mode}_{self.action}"


def setting_order(settings) -> list[Setting]:
    """Constraint modes in mode_order, each with PD targets before torques, then other action spaces."""
    modes = mode_order({s.mode for s in settings})
    actions = list(ACTIONS)
    return sorted(set(settings), key=lambda s: (modes.index(s.mode),
                                               actions.index(s.action) if s.action in actions else len(actions),
                                               s.action))


class SweepError(Exception):
    """The directory is not something the analysis can read (message names the path)."""


@dataclass
class Job:
    dir: Path
    overrides: dict[str, str]  # the job's command-line overrides, key -> value
    config: Config | None  # its .hydra/config.yaml, typed and checked (None: it does not load; see problem)
    eval: EvalResult | None = None  # eval.json (or <evaluation>.json), if readable
    problem: str = ""  # why eval is None, or what is wrong with the job's files
    evaluation: str = "eval"  # which evaluation: eval (the official one), eval_speed_sweep, ...

    @property
    def name(self) -> str:
        return self.dir.name

    @property
    def gait(self) -> str:
        return self.config.gait.name if self.config else "?"

    @property
    def mode(self) -> str:
        return self.config.constraints.name if self.config else "?"

    @property
    def seed(self) -> int:
        return self.config.seed if self.config else -1

    @property
    def action(self) -> str:
        """control.mode, with `_set` for a gait set's policy (ACTIONS)."""
        if self.config is None:
            return "?"
        return f"{self.config.control.mode}_set" if self.is_gait_set else self.config.control.mode

    @property
    def gaits(self) -> list[str]:
        """The gaits this job's policy ran: a gait set's members, else its one gait."""
        return [m.name for m in self._gait_entries]

    @property
    def _gait_entries(self) -> list:
        if self.config is None:
            return []
        return list(self.config.gait.members) if self.is_gait_set else [self.config.gait]

    @property
    def damaged_events(self) -> list[str]:
        """The job's TensorBoard event files that end inside a record (a kill or a full disk mid-write):
        TensorBoard's reader stops there without a word, so the training curve loses what follows."""
        notes = []
        for path in sorted(self.dir.glob("events.out.tfevents.*")):
            at = tfrecord_damage(path)
            if at is not None:
                notes.append(f"{path.name} breaks off at byte {at} of {path.stat().st_size}: the training curve "
                             "ends there")
        return notes

    @property
    def gait_labels(self) -> dict[str, str]:
        """Each gait's label as this job's config gives it (gait.label, a user's --config-dir file, a
        set's members); a gait without one gets its file's label, else its name, as GaitConfig does."""
        return {e.name: e.label or GAIT_LABELS.get(e.name) or e.display_name for e in self._gait_entries}

    @property
    def is_gait_set(self) -> bool:
        return self.config is not None and self.config.gait.is_set

    @property
    def policy_dt(self) -> float:
        """Seconds per policy step: physics timestep x decimation."""
        return self.config.env.dt if self.config else float("nan")

    @property
    def samples(self) -> int:
        """Training samples: envs x steps per env x iterations (0 if the config does not load)."""
        t = self.config.train if self.config else None
        return t.num_envs * t.num_steps_per_env * t.max_iterations if t else 0

    @property
    def setting(self) -> Setting:
        return Setting(self.mode, self.action)

    @property
    def log(self) -> McapContents | None:
        """The evaluation's per-step log, decoded (None without eval.mcap); the last logs decoded are kept,
        not every job's, since one torque job's is about half a gigabyte."""
        if self.mcap is None:
            return None
        stat = self.mcap.stat()
        return _decoded(self.mcap, stat.st_mtime_ns, stat.st_size)

    @property
    def mcap(self) -> Path | None:
        for name in (f"{self.evaluation}.mcap", f"{self.evaluation}.mcap.part"):
            if (self.dir / name).is_file():
                return self.dir / name
        return None


@functools.lru_cache(maxsize=2)
def _decoded(path: Path, mtime_ns: int, size: int) -> McapContents:
    """A log decoded once while it is among the last two asked for (a changed file is read again)."""
    return read_mcap(path)


@dataclass
class Missing:
    overrides: dict[str, str]  # the job's overrides as its directory would record them
    reason: str
    composed: list[str] = field(default_factory=list)  # every override it would have run with, experiment too

    @functools.cached_property
    def config(self) -> Config | None:
        """The config the job would have run with (composed as a fresh run's; None if that fails)."""
        try:
            return compose_config(self.composed or [f"{k}={v}" for k, v in self.overrides.items()])
        except (ConfigError, ValueError, KeyError, HydraException):
            return None

    @property
    def gait(self) -> str:
        return self.config.gait.name if self.config else self.overrides.get("gait", "?")

    @property
    def mode(self) -> str:
        return self.config.constraints.name if self.config else self.overrides.get("constraints", "?")

    @property
    def action(self) -> str:
        if self.config is None:
            return self.overrides.get("control", "?")
        return f"{self.config.control.mode}_set" if self.config.gait.is_set else self.config.control.mode

    @property
    def setting(self) -> Setting:
        return Setting(self.mode, self.action)


@dataclass
class Sweep:
    root: Path
    jobs: list[Job]
    missing: list[Missing] = field(default_factory=list)
    task_overrides: list[str] = field(default_factory=list)  # as given on the command line

    @property
    def failed(self) -> list[Job]:
        return [j for j in self.jobs if j.eval is None]


def _lock_holder(run_dir: Path) -> str | None:
    """Who holds a run directory's lock (a job still training: "pid N since ..."), or None; reads the
    lock file only where it exists, so the analysis writes nothing."""
    import fcntl

    path = Path(run_dir) / rundir.LOCK
    if not path.is_file():
        return None
    with open(path) as f:
        try:
            fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return f.read().strip() or "another process"
        fcntl.flock(f, fcntl.LOCK_UN)
    return None


def tfrecord_damage(path: Path) -> int | None:
    """Where a TFRecord file (TensorBoard's event file) stops being whole records, or None if it is
    whole: each record is an 8-byte length, a 4-byte CRC of it, the data and a 4-byte CRC of the data."""
    import struct

    data = Path(path).read_bytes()
    at = 0
    while at < len(data):
        if at + 12 > len(data):
            return at
        (length,) = struct.unpack_from("<Q", data, at)
        if at + 12 + length + 4 > len(data):
            return at
        at += 12 + length + 4
    return None


def _read_yaml(path: Path):
    try:
        return yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise SweepError(f"{path}: unreadable YAML ({exc})") from None


def _overrides_dict(items: list[str]) -> dict[str, str]:
    out = {}
    for item in items or []:
        key, _, value = str(item).partition("=")
        out[key.lstrip("+~")] = value
    return out


def _load_config(d: Path) -> tuple[Config | None, str]:
    """A job's typed config and "", or None and why it does not load."""
    try:
        return rundir.load_run_config(d), ""
    except (ConfigError, OSError, ValueError) as exc:
        return None, f"{rundir.CONFIG} does not load as a config ({str(exc).splitlines()[0]})"


def _load_job(d: Path, evaluation: str = "eval") -> Job:
    config, unloadable = _load_config(d)
    ov_path = d / rundir.OVERRIDES
    overrides = _overrides_dict(_read_yaml(ov_path) if ov_path.is_file() else [])
    job = Job(dir=d, overrides=overrides, config=config, evaluation=evaluation)
    mismatch = unloadable or _record_mismatch(d, config)
    ev = d / f"{evaluation}.json"
    if ev.is_file():
        try:
            job.eval = rundir.read_eval(ev)
        except (OSError, OutcomeError) as exc:
            job.problem = f"{ev.name} unreadable ({exc})"
    elif evaluation != "eval":
        job.problem = f"no {ev.name} (gait-sweep evaluate {d.parent} eval=... makes it)"
    else:
        failed = d / rundir.FAILED
        if failed.is_file():
            job.problem = "failed: " + failed.read_text().strip().splitlines()[-1]
        else:
            ckpts = rundir.checkpoints(d)
            holder = _lock_holder(d)
            state = f"is running ({holder} holds its lock)" if holder else "did not finish"
            job.problem = (f"no eval.json: the job {state}" +
                           (f" (last checkpoint {ckpts[-1].name})" if ckpts else " (no checkpoint)"))
    if mismatch:
        job.problem = f"{job.problem}; {mismatch}" if job.problem else mismatch
    return job


def _record_mismatch(d: Path, config: Config) -> str:
    """What is wrong between a run's record of its config (.hydra/config.yaml) and its claim (run.json's
    config hash), or "": a directory whose files disagree holds results of an unknown config."""
    import json

    from gait_sweep.run.job import config_hash

    record = d / rundir.RUN_RECORD
    if not record.is_file():
        return ""
    try:
        claimed = json.loads(record.read_text()).get("config_hash")
    except (OSError, ValueError, AttributeError):
        return f"{rundir.RUN_RECORD} unreadable: which config made these results is unknown"
    h = config_hash(config)
    if claimed != h:
        return (f"{rundir.RUN_RECORD} claims config hash {claimed}, but {rundir.CONFIG} hashes to {h}: these results "
                "may be of another config")
    return ""


def _searchpath(hydra_cfg: dict, task: list[str]) -> list[str]:
    """The search path a multirun composed with: the one its command line added, else the studies' for
    a sweep that names a study experiment from before those left conf/ (it ran without one)."""
    recorded = [o for o in hydra_cfg.get("overrides", {}).get("hydra", []) or [] if o.startswith("hydra.searchpath=")]
    if recorded:
        return recorded
    named = [o.split("=", 1)[1] for o in task if o.lstrip("+").startswith("experiment=")]
    studies = [e for e in named if not (CONF_DIR / "experiment" / f"{e}.yaml").is_file()
               and (STUDIES_CONF_DIR / "experiment" / f"{e}.yaml").is_file()]
    return [STUDIES_SEARCHPATH] if studies else []


def expected_jobs(multirun_yaml: dict) -> tuple[list[tuple[dict[str, str], list[str]]], list[str]]:
    """The jobs a multirun asked for (command-line sweeps and hydra.sweeper.params): per job the
    overrides that identify it, as its directory would record them (key -> value; the experiment and
    the settings that name no job, job.not_hashed, left out, so that a sweep resumed with other thread
    counts still finds the jobs it ran before), and the full override list it would run with."""
    hydra_cfg = (multirun_yaml or {}).get("hydra", {})
    task = list(hydra_cfg.get("overrides", {}).get("task", []) or [])
    params = hydra_cfg.get("sweeper", {}).get("params", {}) or {}
    searchpath = _searchpath(hydra_cfg, task)
    unnamed = {"experiment", *not_hashed()}
    jobs = []
    for job in sweep_overrides(task, params):
        pairs = dict(item.partition("=")[::2] for item in job)
        jobs.append(({k.lstrip("+~"): v for k, v in pairs.items() if k.lstrip("+~") not in unnamed}, searchpath + job))
    return jobs, task


def load_sweep(root: Path, evaluation: str = "eval") -> Sweep:
    """A sweep (or single run) directory's jobs with their `evaluation` (eval.json by default, or e.g.
    eval_speed_sweep.json) and the jobs its multirun.yaml asked for that are absent."""
    root = Path(root)
    if not root.is_dir():
        raise SweepError(f"{root}: no such directory")
    if (root / rundir.CONFIG).is_file():  # a single run
        return Sweep(root=root, jobs=[_load_job(root, evaluation)])
    job_dirs = rundir.run_dirs(root)
    mr = root / rundir.MULTIRUN
    if not job_dirs and not mr.is_file():
        from gait_sweep.policy.export import exported_policies

        sidecars = exported_policies(root)
        if not sidecars:
            raise SweepError(f"{root}: not a gait_sweep sweep or run directory, nor a folder of exported policies "
                             f"(no multirun.yaml, no job directory with .hydra/config.yaml, no policy.json)")
        return Sweep(root=root, jobs=[exported_job(side, root, evaluation) for side in sidecars])
    jobs = [_load_job(d, evaluation) for d in job_dirs]
    sweep = Sweep(root=root, jobs=jobs)
    if mr.is_file():
        expected, sweep.task_overrides = expected_jobs(_read_yaml(mr))
        for combo, composed in expected:
            if not any(all(j.overrides.get(k) == v for k, v in combo.items()) for j in jobs):
                sweep.missing.append(Missing(combo, "job directory absent", composed))
    return sweep


def _teachings(root: Path) -> list[tuple[Job, str, Path]]:
    """(student job, gait, teacher's sidecar) for every gait each job of a distilled sweep or run was
    taught, from its teachers.json (gait_sweep.run.distill)."""
    import json

    out = []
    for job in load_sweep(root).jobs:
        record = job.dir / rundir.TEACHERS_RECORD
        if not record.is_file():
            raise SweepError(f"{job.dir}: no {rundir.TEACHERS_RECORD} (not a distilled run)")
        out += [(job, gait, Path(entry["sidecar"])) for gait, entry in json.loads(record.read_text()).items()]
    return out


def teachers_of(root: Path) -> Sweep:
    """The teachers of a distilled sweep or run, each an exported policy read as a job: its sidecar's
    config and the eval.json beside it (or, for a run's export/ folder, in the run directory above)."""
    sidecars = dict.fromkeys(side for _, _, side in _teachings(root))
    return Sweep(root=root, jobs=[exported_job(side, root) for side in sidecars])


def teacher_seeds(root: Path, teachers: Sweep) -> dict[tuple[str, int], int]:
    """(gait, student seed) -> the seed of the teacher (one of `teachers`, teachers_of(root)) that taught
    that gait to that student, so that a student is measured against its own teacher."""
    by_dir = {job.dir: job for job in teachers.jobs}  # exported_job's dir is its sidecar's folder
    return {(gait, student.seed): by_dir[side.parent].seed for student, gait, side in _teachings(root)}


def exported_job(sidecar: Path, root: Path, evaluation: str = "eval") -> Job:
    """An exported policy read as a job: its sidecar's config and the evaluation beside it (or, for a
    run's export/ folder, in the run directory above), so committed policies are analysed like runs."""
    from gait_sweep.policy.export import load_exported

    try:
        cfg, _ = load_exported(sidecar)
    except ConfigError as exc:
        raise SweepError(f"{root}: an exported policy does not load ({exc})") from None
    folder, name = sidecar.parent, f"{evaluation}.json"
    found = next((f / name for f in (folder, folder.parent) if (f / name).is_file()), None)
    job = Job(dir=folder, overrides={}, config=cfg, evaluation=evaluation)
    if found is None:
        job.problem = f"no {name} beside {sidecar}"
    else:
        try:
            job.eval = rundir.read_eval(found)
        except (OSError, OutcomeError) as exc:
            job.problem = f"{found} unreadable ({exc})"
    return job
