"""Distillation: the policy trained as a student of exported per-gait policies (train.distill).

DAgger through rsl-rl's Distillation algorithm and DistillationRunner: the student acts in every env,
each env's teacher (the exported policy of the gait that env runs) labels the step with its own
action, and the student regresses onto the labels. The teachers are policy.onnx files run by
onnxruntime, each on the columns of the student's observation that its own sidecar names, so a gait=none
teacher (no gait slot) teaches beside gait-conditioned ones.

The student has the PPO actor's shape (ppo.actor_hidden_dims, its normaliser, a Gaussian head whose
std is train.distill.noise_std), and every checkpoint also carries it as actor_state_dict: checkpoint
selection, evaluation and export read a distilled run exactly as a PPO one.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from gait_sweep.config import Config, ConfigError
from gait_sweep.config.gait import GaitConfig
from gait_sweep.sim import observations

TEACHER_CLASS = "gait_sweep.run.distill:TeacherSet"


@dataclass(frozen=True)
class Teacher:
    gait: str
    sidecar: Path
    onnx: Path
    columns: list[int]  # the student-observation columns this teacher reads, in its own order
    config_hash: str


def members(cfg: Config) -> list[str]:
    """The gaits a run trains, in the order of the env's member index."""
    return [m.name for m in cfg.gait.members] if cfg.gait.is_set else [cfg.gait.name]


def shared_fields(cfg: Config) -> dict:
    """What a policy must share with a run to teach it or start it (gait_sweep.run.warmstart): the action
    space, the steps, what it observes besides the gait, the robot."""
    from gait_sweep.policy.export import robot_hash

    c = cfg.control
    return {"control.mode": c.mode, "control.action_scale": c.action_scale, "control.action_clip": c.action_clip,
            "control.feedforward": c.feedforward, "control.kp": c.kp, "control.kd": c.kd,
            "env.timestep": cfg.env.timestep, "env.decimation": cfg.env.decimation,
            "env.observe_heading": cfg.env.observe_heading, "robot": robot_hash(cfg)}


def _member(cfg: Config, gait: str) -> GaitConfig:
    return next(m for m in (cfg.gait.members if cfg.gait.is_set else [cfg.gait]) if m.name == gait)


def gait_timing(g: GaitConfig) -> dict:
    """What sets a tracker's state and its observation besides the sequence: a teacher read at another
    stride period (clocked) or time-in-state scale (free) would act on a phase it was not trained on."""
    if g.mode == "clocked":
        return {"gait.mode": g.mode, "gait.period_s": g.period_s}
    return {"gait.mode": g.mode, "gait.max_state_s": g.max_state_s, "gait.max_skip": g.max_skip}


def _read_teacher(i: int, source: Path) -> tuple[Config, Path, Path]:
    """(config, sidecar, onnx) of train.distill.teachers[i]; a ConfigError names the field and the file."""
    from gait_sweep.policy.export import load_one_exported

    key = f"train.distill.teachers[{i}]"
    tcfg, sidecar, onnx_path = load_one_exported(key, source)
    if tcfg.gait.is_set:
        raise ConfigError(f"{key}: {sidecar}: gait: a policy of the gait set {tcfg.gait.name!r}; a teacher runs one gait")
    return tcfg, sidecar, onnx_path


def _columns(key: str, sidecar: Path, tcfg: Config, student: dict[str, slice]) -> list[int]:
    """The student-observation columns of the teacher's own observation, term by term."""
    cols = []
    for t in observations.OBS_TERMS:
        width = t.size(tcfg)
        if not width:
            continue
        have = student[t.name].stop - student[t.name].start
        if have != width:
            raise ConfigError(f"{key}: {sidecar}: observation {t.name}: {width} wide, the student's is {have}")
        cols.extend(range(student[t.name].start, student[t.name].stop))
    return cols


def load_teachers(cfg: Config) -> list[Teacher]:
    """The run's teachers in member order, each checked against the student's config: one per gait the
    run trains, the same action space, steps, robot and contact sequence; a ConfigError names the field
    (train.distill.teachers[i]) and the sidecar."""
    from gait_sweep.run.job import config_hash

    trained, want, student = members(cfg), shared_fields(cfg), observations.layout(cfg)
    by_gait: dict[str, Teacher] = {}
    for i, path in enumerate(cfg.train.distill.teachers):
        key = f"train.distill.teachers[{i}]"
        tcfg, sidecar, onnx_path = _read_teacher(i, Path(path))
        gait = tcfg.gait.name
        if gait not in trained:
            raise ConfigError(f"{key}: {sidecar}: a policy of {gait}, not a gait this run trains ({', '.join(trained)})")
        if gait in by_gait:
            raise ConfigError(f"{key}: {sidecar}: a second teacher of {gait} (the first: {by_gait[gait].sidecar})")
        have = shared_fields(tcfg)
        for name, value in want.items():
            if have[name] != value:
                raise ConfigError(f"{key}: {sidecar}: {name} is {have[name]!r}, the student's is {value!r}")
        ours = _member(cfg, gait)
        if [sorted(s) for s in tcfg.gait.sequence] != [sorted(s) for s in ours.sequence]:
            raise ConfigError(f"{key}: {sidecar}: gait.sequence: not the contact sequence of the student's {gait}")
        theirs = gait_timing(tcfg.gait)  # the same keys once the mode (the first) agrees
        for name, value in gait_timing(ours).items():
            if theirs[name] != value:
                raise ConfigError(f"{key}: {sidecar}: {name} is {theirs[name]!r}, the student's {gait} has {value!r}")
        by_gait[gait] = Teacher(gait, sidecar, onnx_path, _columns(key, sidecar, tcfg, student), config_hash(tcfg))
    missing = [g for g in trained if g not in by_gait]
    if missing:
        raise ConfigError(f"train.distill.teachers: no teacher for {', '.join(missing)} (the run trains "
                          f"{', '.join(trained)}, one teacher each)")
    return [by_gait[g] for g in trained]


def teachers_record(teachers: list[Teacher]) -> str:
    """RUN_DIR/teachers.json: each gait's teacher as given, with its config hash and its ONNX file's
    sha256, so that a distilled run says what taught it even after the teachers' folders have moved."""
    return json.dumps({t.gait: {"sidecar": str(t.sidecar), "config_hash": t.config_hash,
                                "onnx_sha256": hashlib.sha256(t.onnx.read_bytes()).hexdigest()}
                       for t in teachers}, indent=2)


class TeacherSet(nn.Module):
    """rsl-rl's teacher model: one exported policy per gait member, each run on the envs of its gait.

    Built by rsl-rl (Distillation.construct_algorithm) from the runner config's "teacher" entry; reads
    the observation set "teacher" (the policy group and the gait_member group). No parameters: its
    state_dict is empty and the ONNX files are its weights."""

    def __init__(self, obs, obs_groups: dict, obs_set: str, output_dim: int, onnx: list[str],
                 columns: list[list[int]], threads: int = 1):
        super().__init__()
        self.policy_group, self.member_group = obs_groups[obs_set]
        self.output_dim = output_dim
        self.onnx, self.threads = list(onnx), threads
        self.open_sessions()
        self.columns = [np.asarray(c, dtype=np.int64) for c in columns]

    def open_sessions(self, spinning: bool = False) -> None:
        """One onnxruntime session per teacher on the job's CPU share (spinning: the benchmark's baseline,
        gait_sweep.run.resources.onnx_session)."""
        from gait_sweep.run.resources import onnx_session

        self.sessions = [onnx_session(p, self.threads, spinning) for p in self.onnx]
        self.inputs = [s.get_inputs()[0].name for s in self.sessions]

    def forward(self, obs) -> torch.Tensor:
        x = obs[self.policy_group].detach().cpu().numpy().astype(np.float32, copy=False)
        member = obs[self.member_group][:, 0].detach().cpu().numpy().astype(np.int64)
        out = np.zeros((len(x), self.output_dim), dtype=np.float32)
        for g, (session, name, cols) in enumerate(zip(self.sessions, self.inputs, self.columns)):
            rows = np.flatnonzero(member == g)
            if len(rows):
                out[rows] = session.run(None, {name: x[np.ix_(rows, cols)]})[0]
        return torch.from_numpy(out).to(obs[self.policy_group].device)

    def reset(self, dones=None, hidden_state=None) -> None:
        pass


def distillation_config(cfg: Config, ppo_config: dict, teachers: list[Teacher], threads: int) -> dict:
    """rsl-rl's DistillationRunner config: the PPO config's loop, logger and checkpoints, the student in
    the actor's shape, the teachers, and the Distillation algorithm's settings from train.distill."""
    from gait_sweep.sim.env import MEMBER_GROUP

    d = cfg.train.distill
    student = dict(ppo_config["actor"])
    student["distribution_cfg"] = {"class_name": "GaussianDistribution", "init_std": d.noise_std}
    keep = ("num_steps_per_env", "save_interval", "torch_compile_mode", "logger", "check_for_nan")
    return {
        **{k: ppo_config[k] for k in keep},
        "obs_groups": {"student": ["policy"], "teacher": ["policy", MEMBER_GROUP]},
        "student": student,
        "teacher": {"class_name": TEACHER_CLASS, "onnx": [str(t.onnx) for t in teachers],
                    "columns": [t.columns for t in teachers], "threads": threads},
        "algorithm": {"class_name": "Distillation", "num_learning_epochs": d.num_learning_epochs,
                      "gradient_length": d.gradient_length, "learning_rate": d.learning_rate,
                      "max_grad_norm": d.max_grad_norm, "loss_type": d.loss,
                      "use_mixed_precision": cfg.ppo.mixed_precision},
    }


# resuming a distilled run: its student and optimiser (the teachers come from their files)
RESUME = {"student": True, "optimizer": True, "iteration": True}


def with_actor(save):
    """Distillation.save, plus the student as actor_state_dict: the PPO runner of selection, evaluation and
    export loads a distilled checkpoint as it loads its own."""
    def saved() -> dict:
        out = save()
        out["actor_state_dict"] = out["student_state_dict"]
        return out
    return saved
