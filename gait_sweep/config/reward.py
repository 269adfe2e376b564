"""Schemas of the reward group (eq. 4-15) and of the constraint sets (Section 3.4)."""

from __future__ import annotations

from dataclasses import dataclass, field, make_dataclass
from typing import List

from gait_sweep.config.checks import ConfigError, finite, one_of, positive
from gait_sweep.rewards import COST, REWARD, TERMS

# the abort functions of gait_sweep.constraints (Section 3.4), by the names configs use
ABORT_NAMES = ("wrong_contact", "height", "yaw_60", "yaw_40", "corridor")


def _check_weight_signs(self) -> None:
    """Eq. 4 adds rewards and subtracts costs: a weight of the wrong sign would flip a term's meaning."""
    for term in TERMS:
        w = getattr(self, term.name)
        finite("reward.weights", self, term.name)
        if term.kind == REWARD and w < 0:
            raise ConfigError(f"reward.weights.{term.name}: a reward term's weight must be >= 0, got {w}")
        if term.kind == COST and w > 0:
            raise ConfigError(f"reward.weights.{term.name}: a cost term's weight must be <= 0 (eq. 4 subtracts it), "
                              f"got {w}")


# Eq. 4's weights, one field per declared term (gait_sweep.rewards.TERMS), defaulting to the printed
# weight; 0 switches a term off. Built from the declarations so that a term is declared once.
RewardWeights = make_dataclass(
    "RewardWeights", [(t.name, float, field(default=t.weight)) for t in TERMS],
    namespace={"__post_init__": _check_weight_signs, "__module__": __name__,
               "__doc__": "Eq. 4's weights, one per term of gait_sweep.rewards.TERMS; 0 switches a term off."})


@dataclass
class RewardConstants:
    """Eq. 5-14's constants. Those in PER_DT are in units of the policy step dt (the paper's Delta t):
    the reward table multiplies them by dt once (gait_sweep.rewards.per_step)."""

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
    # the commanded velocity is tracked (without it a heavy gait weight learns to pace in place)
    gait_gate: str = "none"  # none | tracking

    def __post_init__(self) -> None:
        one_of("reward.constants", self, "foot_clearance_form", ("printed", "product"))
        one_of("reward.constants", self, "gait_form", ("exact", "per_foot", "signed"))
        one_of("reward.constants", self, "gait_gate", ("none", "tracking"))


@dataclass
class RewardConfig:
    name: str = "paper"
    weights: RewardWeights = field(default_factory=RewardWeights)
    constants: RewardConstants = field(default_factory=RewardConstants)
    # multiplies every weighted term (the same optimum; it sets the critic's target scale, which
    # matters because rsl-rl's clipped value loss moves a value by at most clip_param per update)
    scale: float = 1.0

    def __post_init__(self) -> None:
        positive("reward", self, "scale")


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
