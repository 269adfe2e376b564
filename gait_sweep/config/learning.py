"""Schemas of the learning and measuring groups: ppo (Table 1), train (budgets), eval (Section 5)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional

from gait_sweep.config.checks import ConfigError, at_least_one, non_negative, one_of, positive, unit_interval
from gait_sweep.config.reward import ConstraintsConfig
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, MIN_DISTANCE_M

COMPILE_MODES = ("default", "max-autotune-no-cudagraphs")  # torch.compile's modes without CUDA graphs


@dataclass
class PPOConfig:
    """Table 1, plus what rsl-rl needs that the paper does not print."""

    learning_rate: float = 5e-4
    gamma: float = 0.998
    num_learning_epochs: int = 4
    lam: float = 0.95
    clip_param: float = 0.2
    entropy_coef: float = 0.0
    num_mini_batches: int = 4
    schedule: str = "adaptive"  # adaptive (KL-driven learning rate, Figure 3a) | fixed
    desired_kl: float = 0.01
    value_loss_coef: float = 1.0
    max_grad_norm: float = 1.0
    use_clipped_value_loss: bool = True
    init_noise_std: float = 1.0
    min_std: float = 0.0  # floor of the action std (raisimGymTorch's ANYmal runner keeps 0.2); 0: none
    actor_hidden_dims: List[int] = field(default_factory=lambda: [256, 128, 64])
    critic_hidden_dims: List[int] = field(default_factory=lambda: [256, 128, 64])
    activation: str = "elu"
    obs_normalization: bool = True
    # > 1: the actor is a mixture of this many experts, each an MLP of actor_hidden_dims, blended by a
    # softmax gate (an MLP of actor_gate_hidden_dims) over the same observation (gait_sweep.policy.mixture);
    # 0: one MLP
    actor_experts: int = 0
    actor_gate_hidden_dims: List[int] = field(default_factory=lambda: [64])
    # the actor's hidden layers shared, then one output layer per gait slot (env.gait_slots), the one the
    # observation's slot names (gait_sweep.policy.heads); off: one MLP
    actor_heads: bool = False
    # How the PPO update is computed, not what it optimises; each still changes the rounding, so a run
    # with one switched on is another config (hashed) and a recipe change to measure:
    # rsl-rl's use_mixed_precision: the update's matrix products in bfloat16; faster only where the CPU
    # or GPU computes bfloat16 natively (10x slower on a CPU without those instructions)
    mixed_precision: bool = False
    compile_mode: Optional[str] = None  # rsl-rl's torch_compile_mode for actor and critic: default |
    #                                     max-autotune-no-cudagraphs; None: eager

    def __post_init__(self) -> None:
        positive("ppo", self, "learning_rate", "clip_param", "init_noise_std", "desired_kl", "max_grad_norm")
        at_least_one("ppo", self, "num_learning_epochs", "num_mini_batches")
        non_negative("ppo", self, "entropy_coef", "value_loss_coef", "min_std")
        if self.min_std >= self.init_noise_std:
            raise ConfigError(f"ppo.min_std: must be below ppo.init_noise_std ({self.init_noise_std}), got {self.min_std}")
        unit_interval("ppo", self, "gamma", "lam")
        one_of("ppo", self, "schedule", ("adaptive", "fixed"))
        if self.compile_mode is not None:
            one_of("ppo", self, "compile_mode", COMPILE_MODES)
        non_negative("ppo", self, "actor_experts")
        if self.actor_experts == 1:
            raise ConfigError("ppo.actor_experts: 1 is one MLP with a gate that always says 1 (0 for one MLP, "
                              "2 or more for a mixture)")
        if self.actor_heads and self.actor_experts:
            raise ConfigError("ppo.actor_heads: per-gait heads or a mixture of experts (ppo.actor_experts), not both")
        for name in ("actor_hidden_dims", "critic_hidden_dims", "actor_gate_hidden_dims"):
            dims = getattr(self, name)
            if not dims or any(d < 1 for d in dims):
                raise ConfigError(f"ppo.{name}: a non-empty list of positive layer widths, got {list(dims)}")


DISTILL_LOSSES = ("mse", "huber")
ALGORITHMS = ("ppo", "distill")


@dataclass
class DistillConfig:
    """Train the policy as a student of exported policies instead of by PPO (DAgger, rsl-rl's
    Distillation): the student acts, and every env's teacher, the exported policy of that env's gait,
    labels the step with its action; the student regresses onto the labels. Used when train.algorithm
    is distill (train=distill); gait_sweep/run/distill.py checks each teacher against the run's config."""

    # exported policies (each its folder or its policy.json), one for every gait the run trains: each
    # teaches the gait its sidecar names
    teachers: List[str] = field(default_factory=list)
    learning_rate: float = 1e-3
    num_learning_epochs: int = 2
    # an optimiser step sums the losses of this many per-step batches (train.num_envs samples each)
    gradient_length: int = 4
    loss: str = "mse"  # mse | huber
    # the std of the student's action noise in its own rollouts (action units), so that it visits and is
    # taught the states just off the teachers' paths; the evaluation runs the mean
    noise_std: float = 0.05
    max_grad_norm: float = 1.0

    def __post_init__(self) -> None:
        positive("train.distill", self, "learning_rate", "noise_std", "max_grad_norm")
        at_least_one("train.distill", self, "num_learning_epochs", "gradient_length")
        one_of("train.distill", self, "loss", DISTILL_LOSSES)
        for i, path in enumerate(self.teachers):
            if not isinstance(path, str) or not path:
                raise ConfigError(f"train.distill.teachers[{i}]: the path of an exported policy (its folder or "
                                  f"policy.json), got {path!r}")


@dataclass
class TrainConfig:
    num_envs: int = 1024
    num_steps_per_env: int = 24
    max_iterations: int = 650
    save_interval: int = 50
    # envs 0..log_envs-1 write every training step to RUN_DIR/train.mcap (0: no training MCAP)
    log_envs: int = 1
    algorithm: str = "ppo"  # ppo | distill: taught by train.distill.teachers (conf/train/distill.yaml)
    distill: DistillConfig = field(default_factory=DistillConfig)
    # an exported policy (its folder or policy.json) whose actor, weights and observation normaliser,
    # starts PPO: a distilled student fine-tuned with the rewards, or a committed policy trained further
    # (gait_sweep/run/warmstart.py); the critic, the action noise and the optimiser start fresh
    init_policy: str = ""
    # a shorter run directory of this same config (only max_iterations differs) whose training this run
    # copies and goes on from, instead of training those iterations again (gait_sweep/run/extend.py);
    # not hashed: the extended run is the longer run
    extend_from: str = ""

    @property
    def distilling(self) -> bool:
        return self.algorithm == "distill"

    def __post_init__(self) -> None:
        at_least_one("train", self, "num_envs", "num_steps_per_env", "max_iterations", "save_interval")
        if not 0 <= self.log_envs <= self.num_envs:
            raise ConfigError(f"train.log_envs: between 0 and train.num_envs ({self.num_envs}), got {self.log_envs}")
        one_of("train", self, "algorithm", ALGORITHMS)
        d, steps = self.distill, self.distill.num_learning_epochs * self.num_steps_per_env
        if self.distilling and not d.teachers:
            raise ConfigError("train.distill.teachers: train.algorithm is distill, but no teacher is given (one "
                              "exported policy per gait the run trains: train.distill.teachers=[DIR_A,DIR_B])")
        if d.teachers and not self.distilling:
            raise ConfigError(f"train.distill.teachers: {len(d.teachers)} given, but train.algorithm is "
                              f"{self.algorithm} (train=distill, or train.algorithm=distill)")
        if self.init_policy and self.distilling:
            raise ConfigError(f"train.init_policy: {self.init_policy} would start PPO's actor, but train.algorithm "
                              f"is distill (a student starts fresh; fine-tune it afterwards with train.init_policy)")
        if self.extend_from and self.init_policy:
            raise ConfigError(f"train.extend_from: {self.extend_from} goes on from a run's own checkpoint, so "
                              f"train.init_policy ({self.init_policy}) has nothing to start")
        if self.distilling and steps % d.gradient_length:
            raise ConfigError(f"train.distill.gradient_length: {d.gradient_length} must divide "
                              f"train.distill.num_learning_epochs x train.num_steps_per_env ({steps}), or the "
                              "last steps of each update go untaught")


@dataclass
class SelectConfig:
    """Retrospective best-checkpoint selection (Section 5): every saved checkpoint is run through the
    evaluation protocol and scored; the best one is recorded in RUN_DIR/selection.json.

    score: per eval command, survived fraction x speed accuracy (1 - |v - v_cmd| / v_cmd, floored at 0)
    x (gait_weight: the gait-match fraction, if the run has a gait), averaged over commands.
    last: the final checkpoint, as most codebases do.
    """

    criterion: str = "score"  # score | last
    gait_weight: bool = True  # multiply in the gait-match fraction (runs with a reference gait)
    duration_s: float = 5.0  # s per command when scoring (the final evaluation uses eval.duration_s)

    def __post_init__(self) -> None:
        one_of("eval.select", self, "criterion", ("score", "last"))
        positive("eval.select", self, "duration_s")


@dataclass
class EvalConfig:
    commands: List[List[float]] = field(default_factory=lambda: [[3.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    # a speed grid (conf/eval/speed_sweep.yaml): forward commands {v, 0, 0} for these v (m/s), in place of
    # `commands`; None: evaluate `commands`
    speeds: Optional[List[float]] = None
    duration_s: float = 10.0
    num_envs: int = 5  # per command: episodes per command, each from its own start (standstill_first)
    seed: int = 0  # seeds the start perturbations of the evaluation envs
    # the first episode of each command starts from the exact stance at rest (the paper's standstill),
    # the others from env.init_*_noise perturbations of it; false: every episode perturbed
    standstill_first: bool = True
    # s, the physics step of the evaluation and the checkpoint selection (the policy keeps its rate,
    # env.dt), never coarser than the training's: 1 kHz, where the CoT of 100-400 Hz-trained policies
    # stays within about 3% of its 2 kHz value at 1-3 m/s; None: the training's env.timestep
    physics_timestep: Optional[float] = 0.001
    energy: str = "signed"  # the tables' CoT: signed (eq. 23, the paper) | positive | absolute
    mcap: bool = True  # write every evaluation step to RUN_DIR/eval.mcap
    min_distance_m: float = MIN_DISTANCE_M  # a run that travels less has no CoT ("not defined")
    # a run of the full duration slower than this fraction of its forward command "stood": no success,
    # no CoT in the tables (how a run is named, not what is computed: not in the config hash); 0: off
    min_speed_fraction: float = 0.5
    # footnote 3: the abort set of the final CoT measurements
    aborts: ConstraintsConfig = field(default_factory=lambda: ConstraintsConfig(name="final"))
    select: SelectConfig = field(default_factory=SelectConfig)

    def __post_init__(self) -> None:
        for i, c in enumerate(self.commands):
            if len(c) != 3:
                raise ConfigError(f"eval.commands[{i}]: a triple (vx, vy, yaw rate), got {list(c)}")
        if not self.commands:
            raise ConfigError("eval.commands: at least one command")
        if self.speeds is not None:
            if not self.speeds:
                raise ConfigError("eval.speeds: an empty speed grid (give at least one speed, or null for eval.commands)")
            for i, v in enumerate(self.speeds):
                if not math.isfinite(v) or v <= 0:
                    raise ConfigError(f"eval.speeds[{i}]: a forward speed must be a finite number > 0 m/s, got {v}")
        positive("eval", self, "duration_s")
        if self.physics_timestep is not None:
            positive("eval", self, "physics_timestep")
        non_negative("eval", self, "min_distance_m")
        if not 0.0 <= self.min_speed_fraction < 1.0:
            raise ConfigError(f"eval.min_speed_fraction: must be in [0, 1), got {self.min_speed_fraction}")
        at_least_one("eval", self, "num_envs")
        one_of("eval", self, "energy", ENERGY_DEFINITIONS)

    @property
    def grid(self) -> list[list[float]]:
        """The commands evaluated: each of `speeds` as {v, 0, 0} when a speed grid is given, else `commands`."""
        if self.speeds is not None:
            return [[float(v), 0.0, 0.0] for v in self.speeds]
        return [list(c) for c in self.commands]
