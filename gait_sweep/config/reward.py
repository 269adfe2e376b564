"""Schemas of the reward group (eq. 4-15) and of the constraint sets (Section 3.4).

Both are built from the declarations they configure, so that each fact has one home: the weights from
gait_sweep.mdp.rewards.TERMS, the constants are gait_sweep.mdp.rewards.RewardConstants (eq. 5-14's own
parameters), the constraint sets' fields from gait_sweep.mdp.constraints.ABORTS."""

from __future__ import annotations

from dataclasses import dataclass, field, make_dataclass
from typing import List

from gait_sweep.config.checks import ConfigError, finite, positive
from gait_sweep.mdp.constraints import ABORTS
from gait_sweep.mdp.rewards import COST, REWARD, TERMS, RewardConstants

ABORT_NAMES = tuple(ABORTS)  # the names configs use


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


# Eq. 4's weights, one field per declared term (gait_sweep.mdp.rewards.TERMS), defaulting to the printed
# weight; 0 switches a term off. Built from the declarations so that a term is declared once.
RewardWeights = make_dataclass(
    "RewardWeights", [(t.name, float, field(default=t.weight)) for t in TERMS],
    namespace={"__post_init__": _check_weight_signs, "__module__": __name__,
               "__doc__": "Eq. 4's weights, one per term of gait_sweep.mdp.rewards.TERMS; 0 switches a term off."})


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


def _check_aborts(self) -> None:
    for i, name in enumerate(self.aborts):
        if name not in ABORT_NAMES:
            raise ConfigError(f"constraints.aborts[{i}]: unknown abort {name!r}; known: {list(ABORT_NAMES)}")


# A set of episode aborts (Section 3.4), training's (conf/constraints/) or the final evaluation's: the
# names it uses, each declared abort's thresholds (gait_sweep.mdp.constraints.ABORTS, with their defaults)
# and a grace period. Built from the declarations, so that an abort is declared once.
ConstraintsConfig = make_dataclass(
    "ConstraintsConfig",
    [("name", str, field(default="soft")),
     ("aborts", List[str], field(default_factory=lambda: ["wrong_contact", "height", "yaw_60"])),
     *[(t.name, float, field(default=t.default)) for a in ABORTS.values() for t in a.thresholds],
     ("grace_steps", int, field(default=0))],  # policy steps after reset during which no abort fires
    namespace={"__post_init__": _check_aborts, "__module__": __name__,
               "__doc__": "A set of episode aborts (Section 3.4): the names it uses, the declared aborts' "
                          "thresholds (gait_sweep.mdp.constraints.ABORTS) and a grace period in policy steps."})
