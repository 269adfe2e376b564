"""The paper's reward terms (eq. 3-15) as pure functions over batched arrays, and the term table.

Each term is declared once, in TERMS: its function, its eq. 4 weight as printed (the schema's default:
gait_sweep.config.reward builds RewardWeights from TERMS) and its sign class (a reward's weight is
>= 0, a cost's <= 0: eq. 4 adds rewards and subtracts costs). A function takes the step's `Signals`
(all envs at once: numpy arrays or torch tensors, gait_sweep.sim.arrays) and the per-step constants and
returns one unweighted value per env, of the same kind. The paper's
constants c_* carry a Delta t: `per_step` multiplies them by dt once, centrally, and the functions
use them as they are. `RewardTable` pairs each term with its configured weight; a weight of 0 leaves
the term out of the sum (its episode sum is still logged, at zero cost to learning). Adding a term is
one function and one TERMS line (and its weight in conf/reward/*.yaml where it should differ).

Where the printed equations are ambiguous, the reading taken is stated in the term's docstring.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from gait_sweep.config.checks import ConfigError, non_negative, one_of, positive
from gait_sweep.mdp.geometry import squared_norm
from gait_sweep.sim.arrays import Array, namespace


@dataclass
class RewardConstants:
    """Eq. 5-14's constants. Those in PER_DT are in units of the policy step dt (the paper's Delta t):
    the reward table multiplies them by dt once (gait_sweep.mdp.rewards.per_step)."""

    PER_DT = ("c_v1", "c_w", "c_tau", "c_vj", "c_fcc", "c_vf", "c_sc", "c_boc", "c_atc")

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
    # the commanded velocity is tracked (without it a heavy gait weight learns to pace in place);
    # linear: by max(0, 1 - |v - v_des| / max(|v_des|, MIN_JUDGED_SPEED)), which pays a gait run at
    # half the commanded speed half its reward where eq. 5's sharp kernel pays next to nothing
    gait_gate: str = "none"  # none | tracking | linear
    # with a gate: training iterations before this one pay r_gg ungated, so that the gait is found
    # before the gate asks for speed (a torque policy tracks its command late, and under the gate it
    # has settled on another gait by then); selection and evaluation see the gate
    gait_gate_from_iteration: int = 0
    # with a gate: the share of r_gg paid at any speed, the gate scaling only the rest
    # (floor + (1 - floor) x gate), so a gait is worth something before the policy tracks its
    # command without paying as much as a gait run at the command; 0: the plain gate
    gait_gate_floor: float = 0.0
    # with a gate: over this many iterations from gait_gate_from_iteration on, the share of r_gg paid
    # at any speed falls linearly from all of it to gait_gate_floor, so that a gait found ungated is
    # asked for speed gradually rather than at once; 0: the gate is on at once
    gait_gate_ramp_iterations: int = 0
    # > 0: every reward term (not the costs) is multiplied by exp(-e / gait_error_sigma), e the share of
    # the four feet off the desired contact set, so that a gait error scales all the pay down rather
    # than competing with it (walk-these-ways' positive x exp(negative / sigma)); 0: off
    gait_error_sigma: float = 0.0
    # what that e counts a foot wrong against: "set", the desired set alone; "transition", the nearest
    # of the desired set, its union with the next set (the overlap between two beats) and their
    # intersection (the flight between them), so the sets a gait passes through between beats are no
    # error, where "set" scales a trot's four-foot overlaps down by exp(-2 / sigma)
    gait_error_form: str = "set"
    # > 0, transition form only: the overlap with the next set is no error only once the desired set
    # has been held this long (s), so two successive beats of a four-beat gait cannot land together
    # (Hildebrand's "together": within 1/8 of a stride) and still pay in full; 0: the overlap is
    # tolerated at once
    gait_overlap_after_s: float = 0.0
    # swing_height's reference: the height (m) a foot the desired set leaves in the air should hold,
    # and the kernel's width (m^2 of summed squared error) over which its pay falls to 1/e
    swing_height_target: float = 0.08
    swing_height_sigma: float = 0.01

    def __post_init__(self) -> None:
        non_negative("reward.constants", self, "gait_gate_from_iteration")
        non_negative("reward.constants", self, "gait_error_sigma")
        non_negative("reward.constants", self, "gait_overlap_after_s")
        non_negative("reward.constants", self, "gait_gate_ramp_iterations")
        non_negative("reward.constants", self, "swing_height_target")
        positive("reward.constants", self, "swing_height_sigma")
        if not 0.0 <= self.gait_gate_floor < 1.0:
            raise ConfigError(f"reward.constants.gait_gate_floor: must be in [0, 1) (1 pays r_gg ungated: "
                              f"reward.constants.gait_gate=none), got {self.gait_gate_floor}")
        one_of("reward.constants", self, "foot_clearance_form", ("printed", "product"))
        one_of("reward.constants", self, "gait_form", ("exact", "per_foot", "signed"))
        one_of("reward.constants", self, "gait_gate", ("none", "tracking", "linear"))
        one_of("reward.constants", self, "gait_error_form", ("set", "transition"))


class RewardSettings(Protocol):
    """What the reward table reads of a run's reward config (gait_sweep.config.RewardConfig, whose
    weights schema is built from TERMS below: this module imports nothing of the config)."""

    weights: object  # one float attribute per term of TERMS
    constants: RewardConstants
    scale: float


@dataclass
class Signals:
    """What the reward terms see after one policy step, batched over N envs."""

    dt: float  # policy step (the paper's Delta t)
    base_lin_vel: Array  # (N, 3) base frame
    lin_vel_cmd: Array  # (N, 3) base frame (vx, vy, 0)
    base_ang_vel: Array  # (N, 3) base frame
    ang_vel_cmd: Array  # (N, 3) (0, 0, yaw rate)
    joint_torque: Array  # (N, 12)
    prev_joint_torque: Array  # (N, 12)
    joint_vel: Array  # (N, 12)
    prev_joint_vel: Array  # (N, 12)
    foot_height: Array  # (N, 4) height of the foot sphere's lowest point above the floor
    foot_vel: Array  # (N, 4, 3) world frame
    contact: Array  # (N, 4) bool
    touchdown: Array  # (N, 4) bool, foot made contact in this step
    air_time: Array  # (N, 4) s, duration of the swing that ended at touchdown (0 elsewhere)
    roll: Array  # (N,)
    pitch: Array  # (N,)
    base_height: Array  # (N,)
    base_height_target: float
    base_vz: Array  # (N,) world frame
    prev_base_vz: Array  # (N,)
    gait_desired: Array  # (N, 4) bool: the tracker's desired contact set (all False without a gait)
    gait_next: Array  # (N, 4) bool: the set after it in the sequence (all False without a gait)
    gait_live: Array  # (N,) bool: a gait is set and the tracker is not parked (max_state_s)
    gait_set: Array  # (N,) bool: a gait is set, parked or not
    gait_state_time: Array  # (N,) s the free tracker has held its desired set (0 without a gait)


def logistic_kernel(x: Array) -> Array:
    """Eq. 3: LK(x) = -1 / (e^x + 2 + e^-x), in [-0.25, 0), maximal (-0.25) at x = 0."""
    xp = namespace(x)
    x = xp.clip(x, -50.0, 50.0)  # beyond this LK is 0 to double precision; avoids overflow warnings
    return -1.0 / (xp.exp(x) + 2.0 + xp.exp(-x))


LK_MAX = float(logistic_kernel(np.zeros(1))[0])  # eq. 3 at zero error, -0.25: the kernel's extreme
# m/s: a velocity error is judged relative to the commanded speed, or to this one when the command is
# slower (a standstill command would otherwise make every error infinite); checkpoint selection's
# tracking accuracy uses it too
MIN_JUDGED_SPEED = 0.5


def _lin_vel_error(s: Signals) -> Array:
    """|v - v_des| (m/s), the Euclidean norm that eq. 5's kernel and the linear gate both judge."""
    return namespace(s.base_lin_vel).sqrt(squared_norm(s.base_lin_vel - s.lin_vel_cmd))


def _lin_vel_kernel(s: Signals, k: RewardConstants) -> Array:
    """LK(|c_v2 (v - v_des)|) of eq. 5, in [-0.25, 0)."""
    scale = k.c_v2 * s.dt if k.v_scale_dt else k.c_v2
    return logistic_kernel(namespace(s.base_lin_vel).abs(scale * _lin_vel_error(s)))


def linear_tracking(s: Signals) -> Array:
    """max(0, 1 - |v - v_des| / max(|v_des|, MIN_JUDGED_SPEED)), in [0, 1]: 1 at the commanded
    velocity, 0 at a standstill under a command of MIN_JUDGED_SPEED or more."""
    xp = namespace(s.base_lin_vel)
    speed = xp.sqrt(squared_norm(s.lin_vel_cmd))
    return xp.clip(1.0 - _lin_vel_error(s) / xp.maximum(speed, MIN_JUDGED_SPEED), 0.0, None)


def lin_vel_tracking(s: Signals, k: RewardConstants) -> Array:
    """Eq. 5: r_bv = c_v1 LK(|c_v2 (v - v_des)|), v = [vx, vy, vz] (Euclidean norm of the error)."""
    return k.c_v1 * _lin_vel_kernel(s, k)


def lin_vel_best(cfg: RewardSettings, dt: float) -> float:
    """The most the weighted lin_vel term pays in one policy step (zero tracking error)."""
    return cfg.scale * cfg.weights.lin_vel * cfg.constants.c_v1 * dt * LK_MAX


def ang_vel_tracking(s: Signals, k: RewardConstants) -> Array:
    """Eq. 6: r_bw = c_w LK(|w - w_des|), w = [wx, wy, wz]."""
    err = namespace(s.base_ang_vel).sqrt(squared_norm(s.base_ang_vel - s.ang_vel_cmd))
    return k.c_w * logistic_kernel(err)


def joint_torque(s: Signals, k: RewardConstants) -> Array:
    """Eq. 7: r_jt = c_tau sum tau_i^2."""
    return k.c_tau * namespace(s.joint_torque).sum(s.joint_torque**2, axis=-1)


def joint_speed(s: Signals, k: RewardConstants) -> Array:
    """Eq. 8: r_jv = c_vj sum v_j^2."""
    return k.c_vj * namespace(s.joint_vel).sum(s.joint_vel**2, axis=-1)


def foot_clearance(s: Signals, k: RewardConstants) -> Array:
    """Eq. 9 over swing feet: c_fcc sum ((p_des - p)^2 - v^2) as printed, or the `product` form
    (p_des - p)^2 |v_xy| of Lee et al. 2020, which the text's intent ("penalize raising the foot too
    high") suggests. p is the foot's height, p_des `foot_clearance_height`."""
    xp = namespace(s.foot_height)
    dz2 = (k.foot_clearance_height - s.foot_height) ** 2
    if k.foot_clearance_form == "printed":
        per_foot = dz2 - squared_norm(s.foot_vel)
    else:
        per_foot = dz2 * xp.sqrt(squared_norm(s.foot_vel[..., :2]))
    return k.c_fcc * xp.sum(per_foot * ~s.contact, axis=-1)


def foot_slip(s: Signals, k: RewardConstants) -> Array:
    """Eq. 10 over stance feet: c_vf sum v_f^2."""
    return k.c_vf * namespace(s.foot_vel).sum(squared_norm(s.foot_vel) * s.contact, axis=-1)


def smoothness(s: Signals, k: RewardConstants) -> Array:
    """Eq. 11: c_sc sum ((tau_t - tau_t-1)^2 + (v_t - v_t-1)^2)."""
    d_tau = s.joint_torque - s.prev_joint_torque
    d_vel = s.joint_vel - s.prev_joint_vel
    return k.c_sc * namespace(d_tau).sum(d_tau**2 + d_vel**2, axis=-1)


def body_orientation(s: Signals, k: RewardConstants) -> Array:
    """Eq. 12: c_boc (theta_x + theta_y + (p_z - p_z_des)^2), the angles read as magnitudes |roll|,
    |pitch| (the text penalises deviations; signed angles would reward a tilt)."""
    dz2 = (s.base_height - s.base_height_target) ** 2
    xp = namespace(s.roll)
    return k.c_boc * (xp.abs(s.roll) + xp.abs(s.pitch) + dz2)


def air_time(s: Signals, k: RewardConstants) -> Array:
    """Eq. 13, paid once per swing at touchdown (t_f the swing's duration): c_atc sum (t_f - 0.5),
    less e^t_f once t_f exceeds 1.5 s."""
    t = s.air_time
    xp = namespace(t)
    per_foot = t - k.air_time_offset - xp.where(t > k.air_time_limit, xp.exp(xp.minimum(t, 50.0)), 0.0)
    return k.c_atc * xp.sum(per_foot * s.touchdown, axis=-1)


def body_z_acceleration(s: Signals, k: RewardConstants) -> Array:
    """Eq. 14: (v_z,t - v_z,t-1) / dt, read as a magnitude (the text penalises the acceleration)."""
    return namespace(s.base_vz).abs(s.base_vz - s.prev_base_vz) / s.dt


RewardFn = Callable[[Signals, RewardConstants], Array]


def gait_generation(s: Signals, k: RewardConstants) -> Array:
    """Eq. 15: r_gg = 1 if the measured contact set C_f equals the desired one, else 0 (gait_form
    "exact"); "per_foot" pays the fraction of the four feet whose contact state matches; "signed" pays
    that fraction mapped to [-1, 1] (each foot +1/4 when right, -1/4 when wrong), so a four-foot stand
    or a random stepping pattern earns about 0 and only the reference earns more. With gait_gate
    "tracking" the value is multiplied by eq. 5's kernel normalised to (0, 1] (1 at the commanded
    velocity), so the gait pays only while the robot also moves as commanded: pacing in place earns
    little (gait_gate_floor of it, with a floor); "linear" multiplies it by linear_tracking instead.
    Nothing is paid without a gait or while the tracker is parked beyond max_state_s
    (gait_sweep/sim/gaits.py)."""
    xp = namespace(s.contact)
    agree = s.contact == s.gait_desired
    if k.gait_form == "exact":
        value = xp.astype(xp.all(agree, axis=1), xp.float64)
    elif k.gait_form == "per_foot":
        value = xp.mean(xp.astype(agree, xp.float64), axis=1)
    else:
        value = 2.0 * xp.mean(xp.astype(agree, xp.float64), axis=1) - 1.0
    if k.gait_gate != "none":
        gate = _lin_vel_kernel(s, k) / LK_MAX if k.gait_gate == "tracking" else linear_tracking(s)
        value = value * (k.gait_gate_floor + (1.0 - k.gait_gate_floor) * gate)
    return xp.where(s.gait_live, value, 0.0)


def swing_height(s: Signals, k: RewardConstants) -> Array:
    """Each foot's height against the desired contact set, at every step and ungated (MuJoCo
    Playground's gait tracking pays foot height against a swing reference so): exp(-sum_f (z_f -
    z_ref,f)^2 / swing_height_sigma), z_ref = swing_height_target for a foot the desired set leaves in
    the air and 0 for one it puts down. A dense per-foot signal toward the sequence, where r_gg pays
    only the exact set; nothing without a gait or while the tracker is parked beyond max_state_s."""
    xp = namespace(s.foot_height)
    reference = xp.where(s.gait_desired, 0.0, k.swing_height_target)
    error = xp.sum((s.foot_height - reference) ** 2, axis=1)
    return xp.where(s.gait_live, xp.exp(-error / k.swing_height_sigma), 0.0)


def gait_error_factor(s: Signals, k: RewardConstants) -> Array:
    """exp(-e / gait_error_sigma), e the share of feet whose contact differs from the desired set
    (gait_error_form "set") or from the nearest of it, its overlap and its flight toward the next set
    ("transition"; with gait_overlap_after_s, the overlap only once the set has been held that long): 1
    for the reference, e^(-1/sigma) with every foot wrong; 1 without a gait or with sigma 0. A parked
    tracker (a policy that left the sequence) still judges the feet against its state: parking stops
    r_gg's pay, not the error's scaling."""
    xp = namespace(s.contact)
    if k.gait_error_sigma <= 0.0:
        return xp.ones_like(s.base_height)
    error = _share_off(s.contact, s.gait_desired)
    if k.gait_error_form == "transition":
        overlap = _share_off(s.contact, s.gait_desired | s.gait_next)
        if k.gait_overlap_after_s > 0.0:  # 1e-9: sums of dt are inexact
            overlap = xp.where(s.gait_state_time >= k.gait_overlap_after_s - 1e-9, overlap, error)
        flight = _share_off(s.contact, s.gait_desired & s.gait_next)
        error = xp.minimum(error, xp.minimum(overlap, flight))
    return xp.where(s.gait_set, xp.exp(-error / k.gait_error_sigma), 1.0)


def stray_touchdown(s: Signals, k: RewardConstants) -> Array:
    """The feet that touch down in this step where neither the desired set nor the next one has them
    down: a tap between a foot's beats (a rotary gallop's fore feet landing together as the right hind
    lands), which breaks Hildebrand's one touchdown per stride while the set-based terms see it only for
    the few steps it lasts. Counted while a gait is set, parked or not, as the gait-error factor is."""
    xp = namespace(s.touchdown)
    stray = s.touchdown & ~(s.gait_desired | s.gait_next)
    return xp.where(s.gait_set, xp.sum(xp.astype(stray, xp.float64), axis=1), 0.0)


def _share_off(contact: Array, target: Array) -> Array:
    """(N,) the share of the four feet whose contact differs from the target set's."""
    xp = namespace(contact)
    return xp.mean(xp.astype(contact != target, xp.float64), axis=1)


REWARD, COST = "reward", "cost"


@dataclass(frozen=True)
class RewTerm:
    """One term of eq. 4: its function, its weight as printed in eq. 4, and its sign class."""

    name: str
    fn: RewardFn
    weight: float  # the paper's; the RewardWeights schema's default
    kind: str  # REWARD (weight >= 0) or COST (weight <= 0)


TERMS: tuple[RewTerm, ...] = (
    RewTerm("lin_vel", lin_vel_tracking, 130.0, REWARD),
    RewTerm("ang_vel", ang_vel_tracking, 1.0, REWARD),
    RewTerm("joint_torque", joint_torque, -10.0, COST),
    RewTerm("joint_speed", joint_speed, -10.0, COST),
    RewTerm("foot_clearance", foot_clearance, -100.0, COST),
    RewTerm("foot_slip", foot_slip, -100.0, COST),
    RewTerm("smoothness", smoothness, -0.1, COST),
    RewTerm("orientation", body_orientation, -1000.0, COST),
    RewTerm("air_time", air_time, 0.2, REWARD),
    RewTerm("z_acc", body_z_acceleration, -0.1, COST),
    RewTerm("gait", gait_generation, 0.5, REWARD),  # r_gg, eq. 15 (0 without a gait reference)
    RewTerm("swing_height", swing_height, 0.0, REWARD),  # not the paper's: a lever for forming a gait
    RewTerm("stray_touchdown", stray_touchdown, 0.0, COST),  # not the paper's: a lever for a gait's timing
)


def per_step(k: RewardConstants, dt: float) -> RewardConstants:
    """The constants as one policy step uses them: each c_* the paper gives in units of Delta t
    (RewardConstants.PER_DT) multiplied by dt, once."""
    return dataclasses.replace(k, **{name: getattr(k, name) * dt for name in k.PER_DT})


class RewardTable:
    """Eq. 4: r_final = scale * sum_i w_i r_i, with each weighted term kept for logging."""

    def __init__(self, cfg: RewardSettings, dt: float):
        self.terms = [(t, getattr(cfg.weights, t.name)) for t in TERMS]
        self.constants = cfg.constants  # as configured (c_* per Delta t)
        self.step_constants = per_step(cfg.constants, dt)  # what the term functions get
        self.scale = cfg.scale

    @property
    def names(self) -> list[str]:
        return [t.name for t, _ in self.terms]

    def set_iteration(self, iteration: int) -> None:
        """Training iteration `iteration` begins: r_gg's gate is off before gait_gate_from_iteration;
        from it on the share paid at any speed falls linearly over gait_gate_ramp_iterations from 1 to
        gait_gate_floor, and is the configured floor after that."""
        k = self.constants
        ramp = max(k.gait_gate_ramp_iterations, 1)  # no ramp is a one-iteration one: the floor from `from` on
        done = min(max(iteration - k.gait_gate_from_iteration + 1, 0) / ramp, 1.0)
        floor = 1.0 - done * (1.0 - k.gait_gate_floor)
        on = floor < 1.0
        self.step_constants = dataclasses.replace(self.step_constants, gait_gate=k.gait_gate if on else "none",
                                                  gait_gate_floor=floor if on else k.gait_gate_floor)

    def compute(self, s: Signals) -> tuple[Array, dict[str, Array]]:
        """Total reward (N,) and each term's weighted contribution (N,), the reward terms' scaled by
        gait_error_factor."""
        xp = namespace(s.base_height)
        weighted = {}
        total = xp.zeros_like(s.base_height)
        # off (sigma 0): no per-step array of ones, no multiply per term
        factor = gait_error_factor(s, self.step_constants) if self.constants.gait_error_sigma > 0 else None
        for t, weight in self.terms:
            w = self.scale * weight
            value = w * t.fn(s, self.step_constants) if w != 0.0 else xp.zeros_like(total)
            if factor is not None and t.kind == REWARD:
                value = value * factor
            weighted[t.name] = value
            total = total + value
        if self.constants.only_positive:
            total = xp.maximum(total, 0.0)
        return total, weighted
