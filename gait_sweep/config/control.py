"""Schemas of the control group (conf/control/*.yaml): how actions become torques, and the
training-time schedules of torque output (fading PD prior, torque-limit curriculum)."""

from __future__ import annotations

from dataclasses import dataclass, field

from gait_sweep.config.checks import ConfigError, at_least_one, non_negative, one_of, positive, unit_interval


@dataclass
class PriorConfig:
    """A fading PD prior under a torque policy (DecAP, Sood et al. 2023, arXiv 2310.05714):
    tau = clip(tau_ff + action_scale a + beta(it) [kp (q_ref - q) - kd qdot], +-peak_torque), the PD part
    evaluated by MuJoCo at every physics step, q_ref the stance. beta(it) over training iterations:
    exponential: 0.5^(it / half_life_iterations); linear: 1 - it / end_iteration; both exactly 0 from
    end_iteration on, so the rest of training, checkpoint selection and evaluation are pure torque.
    kp = 0 switches the prior off. With `swing_flexion` > 0, q_ref is a reference motion of the gait
    instead of the stance: a leg that the gait's sequence, stepped through at gait.period_s, has in the
    air is flexed by that many radians at the knee and half of it at the hip (both away from
    straight), which lifts its foot (ANYmal C: 0.05 m at 0.3 rad, 0.09 m at 0.5); the other legs keep
    the stance."""

    kp: float = 0.0  # N m / rad
    kd: float = 0.0  # N m s / rad
    schedule: str = "exponential"  # exponential | linear
    half_life_iterations: float = 50.0  # exponential: iterations for beta to halve
    end_iteration: int = 300  # beta = 0 from this training iteration on
    swing_flexion: float = 0.0  # rad: the gait's reference motion under the prior; 0: the stance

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
        non_negative("control.prior", self, "kp", "kd", "swing_flexion")
        positive("control.prior", self, "half_life_iterations")
        at_least_one("control.prior", self, "end_iteration")
        one_of("control.prior", self, "schedule", ("exponential", "linear"))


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
        unit_interval("control.torque_limit", self, "start_fraction")
        at_least_one("control.torque_limit", self, "end_iteration")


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
        one_of("control", self, "mode", ("torque", "pd"))
        one_of("control", self, "feedforward", ("none", "stance"))
        positive("control", self, "action_scale", "action_clip")
        non_negative("control", self, "kp", "kd")
        if self.mode != "torque" and self.torque_limit.enabled:
            raise ConfigError("control.torque_limit: a torque-limit curriculum is for torque output "
                              f"(control.mode=torque), not mode {self.mode!r}")
        if self.mode != "torque" and self.prior.enabled:
            raise ConfigError("control.prior: a PD prior is for torque output (control.mode=torque); "
                              f"mode {self.mode!r} has kp/kd of its own")
