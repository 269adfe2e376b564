"""Typed schemas for every Hydra config group.

Each group file under conf/ is merged into one of these dataclasses at compose time, so a misspelled
key or a value of the wrong type fails before anything runs, with Hydra naming the key. Fields whose
value must come from the YAML (the robot's numbers) are MISSING here; `validate` turns a missing or
malformed one into an error that names the group file and the field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

LEGS = ("LF", "RF", "LH", "RH")
JOINTS = ("HAA", "HFE", "KFE")
# the abort functions of gait_sweep.constraints (Section 3.4), by the names configs use
ABORT_NAMES = ("wrong_contact", "height", "yaw_60", "yaw_40", "corridor")


class ConfigError(ValueError):
    """A config value is missing or malformed; the message names the file and the field."""


def _check_vec(where: str, value: List[float], n: int) -> None:
    if len(value) != n:
        raise ConfigError(f"{where}: expected {n} numbers, got {len(value)} ({list(value)})")


# --------------------------------------------------------------------------------------------- robot
def _positive(group: str, obj: Any, *names: str) -> None:
    for n in names:
        if not getattr(obj, n) > 0:
            raise ConfigError(f"{group}.{n}: must be > 0, got {getattr(obj, n)}")


def _non_negative(group: str, obj: Any, *names: str) -> None:
    for n in names:
        if getattr(obj, n) < 0:
            raise ConfigError(f"{group}.{n}: must be >= 0, got {getattr(obj, n)}")


def _at_least_one(group: str, obj: Any, *names: str) -> None:
    for n in names:
        if getattr(obj, n) < 1:
            raise ConfigError(f"{group}.{n}: must be >= 1, got {getattr(obj, n)}")


@dataclass
class InertiaConfig:
    """Inertia tensor about the link's centre of mass, in base-frame axes (kg m^2)."""

    ixx: float = MISSING
    iyy: float = MISSING
    izz: float = MISSING
    ixy: float = MISSING
    ixz: float = MISSING
    iyz: float = MISSING


@dataclass
class JointConfig:
    """One leg joint and the link it drives, all in the base frame at zero joint angles."""

    anchor: List[float] = MISSING
    axis: List[float] = MISSING
    range: Optional[List[float]] = None  # None: unlimited
    link_mass: float = MISSING
    link_com: List[float] = MISSING
    link_inertia: InertiaConfig = MISSING


@dataclass
class LegConfig:
    HAA: JointConfig = MISSING
    HFE: JointConfig = MISSING
    KFE: JointConfig = MISSING
    foot_centre: List[float] = MISSING


@dataclass
class BaseLinkConfig:
    mass: float = MISSING
    com: List[float] = MISSING
    inertia: InertiaConfig = MISSING
    collision_hint: str = ""


@dataclass
class FootConfig:
    radius: float = MISSING
    friction: float = MISSING


@dataclass
class ActuatorConfig:
    peak_torque: float = MISSING  # N m
    max_velocity: float = MISSING  # rad/s
    joint_damping: float = MISSING  # N m s / rad, passive


@dataclass
class StandingPoseConfig:
    """Joint angles (HAA, HFE, KFE) per leg and the base height with the feet on the ground."""

    LF: List[float] = MISSING
    RF: List[float] = MISSING
    LH: List[float] = MISSING
    RH: List[float] = MISSING
    base_height: float = MISSING


@dataclass
class CollisionConfig:
    """Collision shapes of the non-foot links: a modelling choice, used to detect wrong contacts."""

    base_radius: float = 0.1  # cylinder along x (the URDF's collision shape)
    base_length: float = 0.75
    hip_radius: float = 0.07  # sphere at the hip link's centre of mass
    thigh_radius: float = 0.04  # capsule from HFE to KFE
    shank_radius: float = 0.03  # capsule from KFE towards the foot...
    shank_fraction: float = 0.6  # ...covering this fraction of the way, so a planted foot never trips it


@dataclass
class RobotConfig:
    """The robot's physical numbers (conf/robot/*.yaml, taken from shared/robots/anymal_c.yaml)."""

    total_mass: float = MISSING
    base: BaseLinkConfig = MISSING
    legs: Dict[str, LegConfig] = MISSING
    foot: FootConfig = MISSING
    actuators: ActuatorConfig = MISSING
    standing_pose: StandingPoseConfig = MISSING
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    notes: List[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        if sorted(self.legs) != sorted(LEGS):
            raise ConfigError(f"robot.legs: expected legs {list(LEGS)}, got {sorted(self.legs)}")
        _check_vec("robot.base.com", self.base.com, 3)
        for leg_name, leg in self.legs.items():
            _check_vec(f"robot.legs.{leg_name}.foot_centre", leg.foot_centre, 3)
            for j in JOINTS:
                joint: JointConfig = getattr(leg, j)
                for vec in ("anchor", "axis", "link_com"):
                    _check_vec(f"robot.legs.{leg_name}.{j}.{vec}", getattr(joint, vec), 3)
                if joint.range is not None:
                    _check_vec(f"robot.legs.{leg_name}.{j}.range", joint.range, 2)
                if joint.link_mass <= 0:
                    raise ConfigError(f"robot.legs.{leg_name}.{j}.link_mass: must be > 0")
            _check_vec(f"robot.standing_pose.{leg_name}", getattr(self.standing_pose, leg_name), 3)
        if self.base.mass <= 0:
            raise ConfigError("robot.base.mass: must be > 0")


# ----------------------------------------------------------------------------------------------- env
@dataclass
class ContactConfig:
    """Floor contact settings (see docs/contact.md for why these values)."""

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


@dataclass
class CurriculumConfig:
    """A forward-speed curriculum (legged_gym's command curriculum): the top of the vx range starts at
    `start_max` and grows by `step` at the end of each episode-length window in which the episodes that
    ended earned, on average, more than `threshold` x the lin_vel sum of a full episode of perfect
    tracking (gait_sweep/commands.py)."""

    enabled: bool = False
    start_max: float = 1.0  # m/s, the first top of the vx range
    step: float = 0.5  # m/s added per promotion
    threshold: float = 0.8  # fraction of the best possible episode lin_vel sum

    def __post_init__(self) -> None:
        _positive("env.command.curriculum", self, "step")
        if not 0.0 < self.threshold <= 1.0:
            raise ConfigError(f"env.command.curriculum.threshold: must be in (0, 1], got {self.threshold}")


@dataclass
class CommandConfig:
    """Velocity commands (vx, vy, yaw rate), sampled once per episode: uniformly within each range, or
    vx from the listed `vx_levels` (e.g. the evaluation speeds), under an optional curriculum."""

    vx: List[float] = field(default_factory=lambda: [0.0, 3.0])  # m/s
    vy: List[float] = field(default_factory=lambda: [0.0, 0.0])  # m/s
    yaw_rate: List[float] = field(default_factory=lambda: [0.0, 0.0])  # rad/s
    vx_levels: List[float] = field(default_factory=list)  # non-empty: vx drawn uniformly from these values
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)

    def __post_init__(self) -> None:
        for name in ("vx", "vy", "yaw_rate"):
            lo_hi = getattr(self, name)
            _check_vec(f"env.command.{name}", lo_hi, 2)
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
    timestep: float = 0.01  # s, physics step (100 Hz; docs/results.md compares 200 Hz)
    decimation: int = 2  # physics steps per policy step (50 Hz policy, the paper's dt = 0.02)
    episode_length_s: float = 20.0
    nthread: int = 2  # mujoco.rollout worker threads
    contact: ContactConfig = field(default_factory=ContactConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    init_joint_noise: float = 0.1  # rad, uniform noise on the stance joint angles at reset
    init_velocity_noise: float = 0.1  # m/s and rad/s, uniform noise on the base twist at reset
    # append sin and cos of the base yaw relative to the episode's start heading to the observation
    # (a state estimator's quantity): without it the policy cannot see a heading it has drifted into
    observe_heading: bool = False

    @property
    def dt(self) -> float:
        return self.timestep * self.decimation

    def __post_init__(self) -> None:
        _positive("env", self, "timestep", "episode_length_s")
        _at_least_one("env", self, "decimation", "nthread")
        _non_negative("env", self, "init_joint_noise", "init_velocity_noise")
        if self.episode_length_s < self.dt:
            raise ConfigError(f"env.episode_length_s: shorter than one policy step ({self.dt} s)")


# ------------------------------------------------------------------------------------------- control
@dataclass
class PriorConfig:
    """A fading PD prior under a torque policy (DecAP, Sood et al. 2023, arXiv 2310.05714):
    tau = clip(tau_ff + action_scale a + beta(it) [kp (q_ref - q) - kd qdot], +-peak_torque), the PD part
    evaluated by MuJoCo at every physics step, q_ref the stance. beta(it) over training iterations:
    exponential: 0.5^(it / half_life_iterations); linear: 1 - it / end_iteration; both exactly 0 from
    end_iteration on, so the rest of training, checkpoint selection and evaluation are pure torque.
    kp = 0 switches the prior off."""

    kp: float = 0.0  # N m / rad
    kd: float = 0.0  # N m s / rad
    schedule: str = "exponential"  # exponential | linear
    half_life_iterations: float = 50.0  # exponential: iterations for beta to halve
    end_iteration: int = 300  # beta = 0 from this training iteration on

    @property
    def enabled(self) -> bool:
        return self.kp > 0.0 or self.kd > 0.0

    def beta(self, iteration: int) -> float:
        """The prior's weight during training iteration `iteration` (0-based)."""
        if not self.enabled or iteration >= self.end_iteration:
            return 0.0
        if self.schedule == "linear":
            return 1.0 - iteration / self.end_iteration
        return 0.5 ** (iteration / self.half_life_iterations)

    def __post_init__(self) -> None:
        _non_negative("control.prior", self, "kp", "kd")
        _positive("control.prior", self, "half_life_iterations")
        _at_least_one("control.prior", self, "end_iteration")
        if self.schedule not in ("exponential", "linear"):
            raise ConfigError(f"control.prior.schedule: 'exponential' or 'linear', got {self.schedule!r}")


@dataclass
class TorqueLimitConfig:
    """A torque-limit curriculum under a torque policy (SATA, RSS 2025): the limit grows linearly from
    start_fraction x the peak torque at iteration 0 to the peak at end_iteration, so early, random
    actions cannot throw the robot; from end_iteration on, and in selection and evaluation, the limit
    is the peak. start_fraction = 1 switches it off."""

    start_fraction: float = 1.0  # of robot.actuators.peak_torque at iteration 0
    end_iteration: int = 100  # the full peak from this training iteration on

    @property
    def enabled(self) -> bool:
        return self.start_fraction < 1.0

    def fraction(self, iteration: int) -> float:
        """The torque limit during training iteration `iteration` (0-based), as a fraction of the peak."""
        if not self.enabled or iteration >= self.end_iteration:
            return 1.0
        return self.start_fraction + (1.0 - self.start_fraction) * iteration / self.end_iteration

    def __post_init__(self) -> None:
        if not 0.0 < self.start_fraction <= 1.0:
            raise ConfigError(f"control.torque_limit.start_fraction: must be in (0, 1], got {self.start_fraction}")
        _at_least_one("control.torque_limit", self, "end_iteration")


@dataclass
class ControlConfig:
    """How the 12 policy outputs become joint torques.

    torque: tau = clip(tau_ff + action_scale * a, +-peak_torque)  (the paper: tau_ff = 0; with
            feedforward=stance, tau_ff holds the standing pose)
    pd:     q_target = q_stance + action_scale * a, tau = clip(kp (q_target - q) - kd qdot, +-peak_torque),
            evaluated by MuJoCo at every physics step.
    """

    mode: str = "pd"  # torque | pd
    action_scale: float = 0.5  # rad per unit action (pd) or N m per unit action (torque)
    kp: float = 80.0
    kd: float = 2.0
    action_clip: float = 10.0  # |a| bound before scaling, as rsl-rl Gaussian samples are unbounded
    # torque mode only: "stance" adds the joint torques that hold the standing pose (measured under PD
    # when the env is built) to the policy's output, so a zero action stands instead of collapsing
    feedforward: str = "none"  # none | stance
    prior: PriorConfig = field(default_factory=PriorConfig)  # torque mode only: a fading PD prior
    torque_limit: TorqueLimitConfig = field(default_factory=TorqueLimitConfig)  # torque mode only

    def __post_init__(self) -> None:
        if self.mode not in ("torque", "pd"):
            raise ConfigError(f"control.mode: must be 'torque' or 'pd', got {self.mode!r}")
        if self.feedforward not in ("none", "stance"):
            raise ConfigError(f"control.feedforward: 'none' or 'stance', got {self.feedforward!r}")
        _positive("control", self, "action_scale", "action_clip")
        _non_negative("control", self, "kp", "kd")
        if self.mode != "torque" and self.torque_limit.enabled:
            raise ConfigError("control.torque_limit: a torque-limit curriculum is for torque output "
                              f"(control.mode=torque), not mode {self.mode!r}")
        if self.mode != "torque" and self.prior.enabled:
            raise ConfigError("control.prior: a PD prior is for torque output (control.mode=torque); "
                              f"mode {self.mode!r} has kp/kd of its own")


# ------------------------------------------------------------------------------------------ rewards
@dataclass
class RewardWeights:
    """Eq. 4's weights, one per term; 0 switches a term off."""

    lin_vel: float = 130.0
    ang_vel: float = 1.0
    joint_torque: float = -10.0
    joint_speed: float = -10.0
    foot_clearance: float = -100.0
    foot_slip: float = -100.0
    smoothness: float = -0.1
    orientation: float = -1000.0
    air_time: float = 0.2
    z_acc: float = -0.1
    gait: float = 0.5  # r_gg, eq. 15 (0 without a gait reference)

    # the sign of each weight is the term's meaning: eq. 4 adds rewards and subtracts costs
    REWARDS = ("lin_vel", "ang_vel", "air_time", "gait")
    COSTS = ("joint_torque", "joint_speed", "foot_clearance", "foot_slip", "smoothness", "orientation", "z_acc")

    def __post_init__(self) -> None:
        for name in self.REWARDS:
            if getattr(self, name) < 0:
                raise ConfigError(f"reward.weights.{name}: a reward term's weight must be >= 0, got {getattr(self, name)}")
        for name in self.COSTS:
            if getattr(self, name) > 0:
                raise ConfigError(f"reward.weights.{name}: a cost term's weight must be <= 0 (eq. 4 subtracts "
                                  f"it), got {getattr(self, name)}")


@dataclass
class RewardConstants:
    """Eq. 5-14's constants. Those named c_* are in units of the policy step dt (the paper's Delta t)."""

    c_v1: float = -10.0
    c_v2: float = -4.0
    c_w: float = -6.0
    c_tau: float = 0.0005
    c_vj: float = 0.003
    c_fcc: float = 0.1
    c_vf: float = 2.0
    c_sc: float = 0.04
    c_boc: float = 0.04
    c_atc: float = 2.0
    # eq. 5's error scale is c_v2 * dt; `v_scale_dt` False uses c_v2 as a plain factor (1/m/s)
    v_scale_dt: bool = True
    foot_clearance_height: float = 0.1  # m, p_des of eq. 9: swing-foot height above the floor
    foot_clearance_form: str = "printed"  # printed: (dz^2 - v^2) | product: dz^2 * |v_xy|
    air_time_offset: float = 0.5  # s, eq. 13
    air_time_limit: float = 1.5  # s, eq. 13
    only_positive: bool = False  # clip the per-step total at 0 (legged_gym's trick against early aborts)
    # eq. 15: exact pays 1 only when all four feet match the desired set (the paper); per_foot pays the
    # fraction of feet that match (denser: one foot right is worth something); signed maps that fraction
    # to [-1, 1] (a wrong foot costs what a right one pays). All obey the tracker's anti-parking guard.
    gait_form: str = "exact"
    # tracking: r_gg is multiplied by eq. 5's kernel normalised to (0, 1], so a gait pays only while
    # the commanded velocity is tracked (without it a heavy gait weight learns to pace in place)
    gait_gate: str = "none"  # none | tracking

    def __post_init__(self) -> None:
        if self.foot_clearance_form not in ("printed", "product"):
            raise ConfigError(
                f"reward.constants.foot_clearance_form: 'printed' or 'product', got {self.foot_clearance_form!r}"
            )
        if self.gait_form not in ("exact", "per_foot", "signed"):
            raise ConfigError(f"reward.constants.gait_form: 'exact', 'per_foot' or 'signed', got {self.gait_form!r}")
        if self.gait_gate not in ("none", "tracking"):
            raise ConfigError(f"reward.constants.gait_gate: 'none' or 'tracking', got {self.gait_gate!r}")


@dataclass
class RewardConfig:
    name: str = "paper"
    weights: RewardWeights = field(default_factory=RewardWeights)
    constants: RewardConstants = field(default_factory=RewardConstants)
    # multiplies every weighted term (the same optimum; it sets the critic's target scale, which
    # matters because rsl-rl's clipped value loss moves a value by at most clip_param per update)
    scale: float = 1.0

    def __post_init__(self) -> None:
        _positive("reward", self, "scale")


# ----------------------------------------------------------------------------------- constraints
@dataclass
class ConstraintsConfig:
    """A set of episode aborts (Section 3.4): training's (conf/constraints/) or the final evaluation's."""

    name: str = "soft"
    aborts: List[str] = field(default_factory=lambda: ["wrong_contact", "height", "yaw_60"])
    height_below: float = 0.2  # m below the initial base height (eq. 17)
    height_above: float = 0.1  # m above it
    corridor_x_min: float = -0.3  # m, eq. 20: no further back than this from the start
    corridor_y_max: float = 0.1  # m, eq. 20: no further sideways than this from the start line
    grace_steps: int = 0  # policy steps after reset during which no abort fires

    def __post_init__(self) -> None:
        for i, name in enumerate(self.aborts):
            if name not in ABORT_NAMES:
                raise ConfigError(f"constraints.aborts[{i}]: unknown abort {name!r}; known: {list(ABORT_NAMES)}")


# ----------------------------------------------------------------------------------------- gaits
@dataclass
class GaitConfig:
    """A reference gait: a cyclic list of foot-ground contact sets (Section 2.3), and how it is tracked.

    free (the paper): the desired set is the tracker's current state; the tracker moves on when the
    measured contact set equals the next state (or, with `max_skip` > 0, one of the states after it);
    the policy sets the timing. clocked: the desired state follows a fixed cycle, state k of K during
    phase [k/K, (k+1)/K) of `period_s`. See gait_sweep/gaits.py and docs/gaits.md.
    """

    name: str = "none"
    # contact sets over LF RF LH RH; [] = none. Typed Any so that a malformed entry gets our message
    # naming its index (OmegaConf's nested-list errors lose the path).
    sequence: List[Any] = field(default_factory=list)
    mode: str = "free"  # free | clocked
    period_s: float = 0.5  # clocked: stride period
    max_skip: int = 0  # free: states the tracker may jump over in one policy step
    max_state_s: float = 0.5  # free: r_gg stops paying after this long in one state (no parking)

    def __post_init__(self) -> None:
        if self.mode not in ("free", "clocked"):
            raise ConfigError(f"gait.mode: 'free' or 'clocked', got {self.mode!r}")
        if self.name != "none" and not self.sequence:
            raise ConfigError("gait.sequence: empty; a gait needs at least two contact sets (use gait=none for no reference)")
        if len(self.sequence) == 1:
            raise ConfigError("gait.sequence: a single contact set is a pose, not a gait; give at least two")
        for i, entry in enumerate(self.sequence):
            if not isinstance(entry, list) or not all(isinstance(leg, str) for leg in entry):
                raise ConfigError(f"gait.sequence[{i}]: expected a list of leg names such as [LF, RH], got {entry!r}")
            for leg in entry:
                if leg not in LEGS:
                    raise ConfigError(f"gait.sequence[{i}]: unknown leg {leg!r} in {list(entry)}; legs are {list(LEGS)}")
            if len(set(entry)) != len(entry):
                raise ConfigError(f"gait.sequence[{i}]: a leg is listed twice in {list(entry)}")
        k = len(self.sequence)
        for i in range(k):
            j = (i + 1) % k
            if set(self.sequence[i]) == set(self.sequence[j]):
                where = f"gait.sequence[{i}] and [{j}]" + (" (the cycle wraps around)" if j == 0 else "")
                raise ConfigError(f"{where}: the same contact set {list(self.sequence[i])} twice in a row")
        if self.period_s <= 0:
            raise ConfigError(f"gait.period_s: must be > 0, got {self.period_s}")
        if not 0 <= self.max_skip <= max(0, k - 2):
            raise ConfigError(f"gait.max_skip: must be in [0, {max(0, k - 2)}] for {k} states, got {self.max_skip}")
        if self.max_state_s <= 0:
            raise ConfigError(f"gait.max_state_s: must be > 0, got {self.max_state_s}")


# ----------------------------------------------------------------------------------------- PPO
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

    def __post_init__(self) -> None:
        _positive("ppo", self, "learning_rate", "clip_param", "init_noise_std", "desired_kl", "max_grad_norm")
        _at_least_one("ppo", self, "num_learning_epochs", "num_mini_batches")
        _non_negative("ppo", self, "entropy_coef", "value_loss_coef", "min_std")
        if self.min_std >= self.init_noise_std:
            raise ConfigError(f"ppo.min_std: must be below ppo.init_noise_std ({self.init_noise_std}), got {self.min_std}")
        for name in ("gamma", "lam"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ConfigError(f"ppo.{name}: must be in (0, 1], got {getattr(self, name)}")
        if self.schedule not in ("adaptive", "fixed"):
            raise ConfigError(f"ppo.schedule: 'adaptive' or 'fixed', got {self.schedule!r}")
        for name in ("actor_hidden_dims", "critic_hidden_dims"):
            dims = getattr(self, name)
            if not dims or any(d < 1 for d in dims):
                raise ConfigError(f"ppo.{name}: a non-empty list of positive layer widths, got {list(dims)}")


@dataclass
class TrainConfig:
    num_envs: int = 1024
    num_steps_per_env: int = 24
    max_iterations: int = 600
    save_interval: int = 50
    # envs 0..log_envs-1 write every training step to RUN_DIR/train.mcap (0: no training MCAP)
    log_envs: int = 1

    def __post_init__(self) -> None:
        for name in ("num_envs", "num_steps_per_env", "max_iterations", "save_interval"):
            if getattr(self, name) < 1:
                raise ConfigError(f"train.{name}: must be >= 1, got {getattr(self, name)}")
        if not 0 <= self.log_envs <= self.num_envs:
            raise ConfigError(f"train.log_envs: between 0 and train.num_envs ({self.num_envs}), got {self.log_envs}")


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
        if self.criterion not in ("score", "last"):
            raise ConfigError(f"eval.select.criterion: 'score' or 'last', got {self.criterion!r}")


@dataclass
class EvalConfig:
    commands: List[List[float]] = field(default_factory=lambda: [[3.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    duration_s: float = 10.0
    num_envs: int = 1  # per command: episodes per command, each from its own randomised start
    seed: int = 0  # seeds the start perturbations of the evaluation envs
    energy: str = "signed"  # the tables' CoT: signed (eq. 23, the paper) | positive | absolute
    mcap: bool = True  # write every evaluation step to RUN_DIR/eval.mcap
    min_distance_m: float = 0.05  # a run that travels less has no CoT ("not defined")
    # footnote 3: the abort set of the final CoT measurements
    aborts: ConstraintsConfig = field(default_factory=lambda: ConstraintsConfig(name="final"))
    select: SelectConfig = field(default_factory=SelectConfig)

    def __post_init__(self) -> None:
        from gait_sweep.energy import ENERGY_DEFINITIONS

        for i, c in enumerate(self.commands):
            if len(c) != 3:
                raise ConfigError(f"eval.commands[{i}]: a triple (vx, vy, yaw rate), got {list(c)}")
        if not self.commands:
            raise ConfigError("eval.commands: at least one command")
        if self.duration_s <= 0:
            raise ConfigError(f"eval.duration_s: must be > 0, got {self.duration_s}")
        if self.num_envs < 1:
            raise ConfigError(f"eval.num_envs: must be >= 1, got {self.num_envs}")
        if self.energy not in ENERGY_DEFINITIONS:
            raise ConfigError(f"eval.energy: one of {list(ENERGY_DEFINITIONS)}, got {self.energy!r}")


@dataclass
class Config:
    robot: RobotConfig = MISSING
    env: EnvConfig = MISSING
    control: ControlConfig = MISSING
    reward: RewardConfig = MISSING
    constraints: ConstraintsConfig = MISSING
    gait: GaitConfig = MISSING
    ppo: PPOConfig = MISSING
    train: TrainConfig = MISSING
    eval: EvalConfig = MISSING
    seed: int = 0
    device: str = "cpu"  # cpu | cuda | cuda:N (the network; physics is MuJoCo on the CPU)
    torch_threads: int = 2
    evaluate_after_training: bool = True
    analysis_report: bool = True  # a multirun builds SWEEP_DIR/report when it ends (analysis.callback)

    def __post_init__(self) -> None:
        if self.env.command.curriculum.enabled and self.reward.weights.lin_vel <= 0:
            raise ConfigError("env.command.curriculum.enabled: the curriculum judges tracking by the lin_vel "
                              f"reward, but reward.weights.lin_vel is {self.reward.weights.lin_vel}")
        prior = self.control.prior
        if prior.enabled and prior.end_iteration >= self.train.max_iterations:
            raise ConfigError(f"control.prior.end_iteration: {prior.end_iteration} must be below "
                              f"train.max_iterations ({self.train.max_iterations}), so training ends pure torque")
        limit = self.control.torque_limit
        if limit.enabled and limit.end_iteration >= self.train.max_iterations:
            raise ConfigError(f"control.torque_limit.end_iteration: {limit.end_iteration} must be below "
                              f"train.max_iterations ({self.train.max_iterations}), so training ends at the peak")


GROUPS = ("robot", "env", "control", "reward", "constraints", "gait", "ppo", "train", "eval")


def register_schemas() -> None:
    ConfigStore.instance().store(name="gait_sweep_schema", node=Config)


def _group_file(key: str) -> str:
    """The group file a top-level key came from: Hydra's chosen option, looked up on its search path."""
    try:
        from hydra.core.hydra_config import HydraConfig

        runtime = HydraConfig.get().runtime
    except ValueError:  # composed outside a Hydra app
        return "the composed config"
    choice = runtime.choices.get(key)
    if not choice:
        return "the composed config"
    for source in runtime.config_sources:
        if source.schema == "file":
            candidate = Path(source.path) / key / f"{choice}.yaml"
            if candidate.is_file():
                return str(candidate)
    return f"{key}/{choice}.yaml"


def _to_object(build, where, prefix: str = ""):
    """Run an OmegaConf build step; a bad field becomes a ConfigError naming its file and field.

    `where(key)` names the file of a top-level key; `prefix` is prepended to OmegaConf's key path.
    """
    try:
        return build()
    except ConfigError as exc:
        raise ConfigError(f"{where(str(exc).split('.', 1)[0])}: {exc}") from None
    except OmegaConfBaseException as exc:
        key = getattr(exc, "full_key", None)
        full_key = prefix + str(key) if key not in (None, "") else prefix.rstrip(".")
        msg = str(exc).splitlines()[0]
        raise ConfigError(f"{where(full_key.split('.', 1)[0])}: field '{full_key}': {msg}") from None


def validate(cfg: DictConfig) -> Config:
    """Build typed objects from a composed config; a bad field raises ConfigError naming file and field."""
    obj = _to_object(lambda: OmegaConf.to_object(cfg), _group_file)
    assert isinstance(obj, Config)
    return obj


def load_group_file(path: str | Path, schema: type, key: str) -> Any:
    """Load and check one group file on its own (outside Hydra) against its schema; errors name the
    file and the field, e.g. `load_group_file("conf/gait/trot.yaml", GaitConfig, "gait")`."""
    path = Path(path)

    def build() -> Any:
        merged = OmegaConf.merge(OmegaConf.structured(schema), OmegaConf.load(path))
        return OmegaConf.to_object(merged)

    return _to_object(build, lambda _key: str(path), prefix=f"{key}.")


def load_robot(path: str | Path) -> RobotConfig:
    robot = load_group_file(path, RobotConfig, "robot")
    assert isinstance(robot, RobotConfig)
    return robot


def load_gait(path: str | Path) -> GaitConfig:
    gait = load_group_file(path, GaitConfig, "gait")
    assert isinstance(gait, GaitConfig)
    return gait


def config_json(cfg: Config) -> str:
    """The resolved config as JSON, for logs that must say what produced them (MCAP metadata)."""
    import dataclasses
    import json

    return json.dumps(dataclasses.asdict(cfg), sort_keys=True)
