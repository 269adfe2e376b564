"""Schema of the gait group (conf/gait/*.yaml): a reference gait as a cycle of contact sets."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List

from gait_sweep.config.checks import ConfigError, one_of, positive
from gait_sweep.config.robot import LEGS


@dataclass
class GaitConfig:
    """A reference gait: a cyclic list of foot-ground contact sets (Section 2.3), and how it is tracked.

    free (the paper): the desired set is the tracker's current state; the tracker moves on when the
    measured contact set equals the next state (or, with `max_skip` > 0, one of the states after it);
    the policy sets the timing. clocked: the desired state follows a fixed cycle, state k of K during
    phase [k/K, (k+1)/K) of `period_s`. See gait_sweep/gaits.py and docs/gaits.md.
    """

    name: str = "none"
    label: str = ""  # for tables and figures; "" -> the name, capitalised, underscores as spaces
    # contact sets over LF RF LH RH; [] = none. Typed Any so that a malformed entry gets our message
    # naming its index (OmegaConf's nested-list errors lose the path).
    sequence: List[Any] = field(default_factory=list)
    mode: str = "free"  # free | clocked
    period_s: float = 0.5  # clocked: stride period
    max_skip: int = 0  # free: states the tracker may jump over in one policy step
    max_state_s: float = 0.5  # free: r_gg stops paying after this long in one state (no parking)

    @property
    def display_name(self) -> str:
        return self.label or self.name.replace("_", " ").capitalize()

    def __post_init__(self) -> None:
        one_of("gait", self, "mode", ("free", "clocked"))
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
        positive("gait", self, "period_s", "max_state_s")
        if not 0 <= self.max_skip <= max(0, k - 2):
            raise ConfigError(f"gait.max_skip: must be in [0, {max(0, k - 2)}] for {k} states, got {self.max_skip}")
