"""Schemas of the env group (conf/env/*.yaml): physics rates, contact, solver, commands, resets."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List

from gait_sweep.config.checks import ConfigError, at_least_one, non_negative, positive, unit_interval, vector

BACKENDS = ("mujoco", "warp")  # the physics backends (gait_sweep.sim.physics)


@dataclass
class ContactConfig:
    """Floor contact settings: MuJoCo's default softness plus its noslip pass, which stops a planted
    foot's slow creep (the stand test holds 10 s with a drop and slide under 2 cm)."""

    solref: List[float] = field(default_factory=lambda: [0.02, 1.0])  # MuJoCo's default
    solimp: List[float] = field(default_factory=lambda: [0.9, 0.95, 0.001, 0.5, 2.0])  # MuJoCo's default
    cone: str = "pyramidal"  # pyramidal | elliptic
    impratio: float = 1.0
    condim: int = 3
    noslip_iterations: int = 2  # the noslip pass removes the soft contacts' creep of planted feet


@dataclass
class SolverConfig:
    solver: str = "newton"  # newton | cg | pgs
    iterations: int = 8
    ls_iterations: int = 8
    tolerance: float = 1e-8

    def __post_init__(self) -> None:
        if self.solver not in ("newton", "cg", "pgs"):
            raise ConfigError(f"env.solver.solver: newton, cg or pgs, got {self.solver!r}")


@dataclass
class CurriculumConfig:
    """A forward-speed curriculum (legged_gym's command curriculum): the top of the vx range starts at
    `start_max` and grows by `step` at the end of each episode-length window in which the episodes that
    ended earned, on average, more than `threshold` x the lin_vel sum of a full episode of perfect
    tracking (gait_sweep/sim/commands.py). With `gait_threshold` > 0 those episodes must also have
    matched the reference gait in at least that share of their steps (walk-these-ways widens a gait's
    speed range only once its contact reward is high), so a gait is formed before it is asked to run
    faster. An env with no reference gait (gait=none) is judged on its tracking alone."""

    enabled: bool = False
    start_max: float = 1.0  # m/s, the first top of the vx range
    step: float = 0.5  # m/s added per promotion
    threshold: float = 0.8  # fraction of the best possible episode lin_vel sum
    gait_threshold: float = 0.0  # share of an episode's steps on the desired contact set; 0: not judged

    def __post_init__(self) -> None:
        positive("env.command.curriculum", self, "step")
        unit_interval("env.command.curriculum", self, "threshold")
        unit_interval("env.command.curriculum", self, "gait_threshold", closed_low=True)
        if self.gait_threshold > 0 and not self.enabled:
            raise ConfigError(f"env.command.curriculum.gait_threshold: {self.gait_threshold} judges the gait before "
                              "a promotion, but the curriculum is off (env.command.curriculum.enabled)")


@dataclass
class CommandConfig:
    """Velocity commands (vx, vy, yaw rate), sampled at each episode start: uniformly within each range,
    or vx from the listed `vx_levels` (e.g. the evaluation speeds), under an optional curriculum. With
    `resample_s` each env also redraws its command within the episode, after an interval drawn
    uniformly in [low, high] seconds (Isaac Lab's resampling_time_range), so training sees speed-ups and
    slow-downs from a moving start, not only from a standstill. Evaluation pins its commands."""

    vx: List[float] = field(default_factory=lambda: [0.0, 3.0])  # m/s
    vy: List[float] = field(default_factory=lambda: [0.0, 0.0])  # m/s
    yaw_rate: List[float] = field(default_factory=lambda: [0.0, 0.0])  # rad/s
    vx_levels: List[float] = field(default_factory=list)  # non-empty: vx drawn uniformly from these values
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    resample_s: List[float] = field(default_factory=list)  # [low, high] s between redraws; empty: once per episode

    def __post_init__(self) -> None:
        if self.resample_s:
            vector("env.command.resample_s", self.resample_s, 2)
            lo, hi = self.resample_s
            if not 0 < lo <= hi:
                raise ConfigError(f"env.command.resample_s: needs 0 < low <= high, got {list(self.resample_s)}")
        for name in ("vx", "vy", "yaw_rate"):
            lo_hi = getattr(self, name)
            vector(f"env.command.{name}", lo_hi, 2)
            if lo_hi[0] > lo_hi[1]:
                raise ConfigError(f"env.command.{name}: low {lo_hi[0]} > high {lo_hi[1]}")
        for i, v in enumerate(self.vx_levels):
            if not self.vx[0] <= v <= self.vx[1]:
                raise ConfigError(f"env.command.vx_levels[{i}]: {v} lies outside env.command.vx {list(self.vx)}")
        cur = self.curriculum
        if cur.enabled and not self.vx[0] <= cur.start_max <= self.vx[1]:
            raise ConfigError(f"env.command.curriculum.start_max: {cur.start_max} lies outside env.command.vx "
                              f"{list(self.vx)}")
        if cur.enabled and self.vx_levels and min(self.vx_levels) > cur.start_max:
            raise ConfigError(f"env.command.curriculum.start_max: {cur.start_max} is below every vx level "
                              f"{list(self.vx_levels)}: no command to start from")


@dataclass
class EnvConfig:
    timestep: float = 0.01  # s, the training physics step (100 Hz); eval.physics_timestep sets evaluation's
    decimation: int = 2  # physics steps per policy step (50 Hz policy, the paper's dt = 0.02)
    episode_length_s: float = 20.0
    # the physics backend (gait_sweep.sim.physics): mujoco (mujoco.rollout, C, float64) or warp (MuJoCo Warp's
    # batched worlds on the config's device, float32; pip install -e ".[warp]")
    backend: str = "mujoco"
    nthread: int = 0  # mujoco.rollout worker threads; 0: this job's share of the CPUs (gait_sweep.run.resources)
    contact: ContactConfig = field(default_factory=ContactConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    init_joint_noise: float = 0.1  # rad, uniform noise on the stance joint angles at reset
    init_velocity_noise: float = 0.1  # m/s and rad/s, uniform noise on the base twist at reset
    # append sin and cos of the base yaw relative to the episode's start heading to the observation
    # (a state estimator's quantity): without it the policy cannot see a heading it has drifted into
    observe_heading: bool = True
    # gait names, each a column of a one-hot slot at the observation's end: 1 in the column of the gait an
    # env runs (a gait set's member), zeros for a gait not named, so one policy is told which gait it runs
    # rather than left to tell it from the reference's pattern (empty: no slot)
    gait_slots: list[str] = field(default_factory=list)

    @property
    def dt(self) -> float:
        return self.timestep * self.decimation

    def __post_init__(self) -> None:
        positive("env", self, "timestep", "episode_length_s")
        at_least_one("env", self, "decimation")
        if self.backend not in BACKENDS:
            raise ConfigError(f"env.backend: one of {', '.join(BACKENDS)}, got {self.backend!r}")
        if self.backend == "warp" and self.solver.solver == "pgs":
            raise ConfigError("env.solver.solver: pgs is not in MuJoCo Warp; with env.backend=warp use newton or cg")
        if self.nthread < 0:
            raise ConfigError(f"env.nthread: must be >= 0 (0: this job's share of the CPUs), got {self.nthread}")
        non_negative("env", self, "init_joint_noise", "init_velocity_noise")
        for i, name in enumerate(self.gait_slots):
            if not isinstance(name, str) or not name or name in self.gait_slots[:i]:
                raise ConfigError(f"env.gait_slots[{i}]: a gait name given once, got {name!r}")
        if self.episode_length_s < self.dt:
            raise ConfigError(f"env.episode_length_s: shorter than one policy step ({self.dt} s)")
