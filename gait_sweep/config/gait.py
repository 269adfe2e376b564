"""Schema of the gait group (conf/gait/*.yaml): a reference gait as a cycle of contact sets."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, List

from gait_sweep.config.checks import ConfigError, one_of, positive, unit_interval
from gait_sweep.config.robot import LEGS


@dataclass
class DrawStage:
    """From training iteration `from_iteration` on, a gait set draws by these weights (one per entry of
    gait.gaits) instead of gait.weights: a curriculum that fixes which gaits are practised when."""

    from_iteration: int = 0
    weights: List[float] = field(default_factory=list)


@dataclass
class AdaptiveDrawConfig:
    """A gait set's draw that follows the training (a curriculum over gaits): each member's weight is
    its gait.weights entry times its shortfall, clip(1 - match / goal, floor, 1), where match is the
    member's running gait match over training steps (an exponential average at `rate` per policy step).
    A gait that lags is drawn more; one at its goal keeps `floor` of its weight, so it is not forgotten.
    `none` (no match to measure) takes the mean shortfall of the others. goal = 0 switches it off: the
    draw is gait.weights alone."""

    goal: float = 0.0  # the gait match at which a member's weight has fallen to `floor`; 0 = off
    floor: float = 0.1  # the smallest factor on a member's weight
    rate: float = 0.002  # per policy step: a time constant of 500 steps (about 20 iterations of 24)

    @property
    def enabled(self) -> bool:
        return self.goal > 0.0

    def __post_init__(self) -> None:
        unit_interval("gait.adaptive", self, "goal", closed_low=True)
        unit_interval("gait.adaptive", self, "floor", "rate")


# how a gait is tracked (free or on a clock, and the clock's period): a set's members take the set's
GAIT_TIMING = ("mode", "period_s")


@dataclass
class GaitConfig:
    """A reference gait: a cyclic list of foot-ground contact sets (Section 2.3), and how it is tracked.

    free (the paper): the desired set is the tracker's current state; the tracker moves on when the
    measured contact set equals the next state (or, with `max_skip` > 0, one of the states after it);
    the policy sets the timing. clocked: the desired state follows a fixed cycle, state k of K during
    phase [k/K, (k+1)/K) of `period_s`. The tracker is gait_sweep/sim/gaits.py.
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
    # One policy for several gaits: the names of gait group files (conf/gait/<name>.yaml, or a user's
    # --config-dir) that training draws from, per env at every episode start; `none` is the row
    # without a reference (gait slot zero, no r_gg). [] = this file's own sequence.
    gaits: List[str] = field(default_factory=list)
    weights: List[float] = field(default_factory=list)  # the draw's weight per entry of gaits; [] = equal
    # the entries of gaits as loaded when the run was composed (filled then, kept in the run's record so
    # that re-evaluating it needs no conf files); not set by hand
    members: List[Any] = field(default_factory=list)
    adaptive: AdaptiveDrawConfig = field(default_factory=AdaptiveDrawConfig)  # a set's curriculum over gaits
    # a set's staged curriculum: [{from_iteration: 0, weights: [0, 1]}, {from_iteration: 200, weights: [1, 1]}]
    # draws only the second gait until iteration 200, then both; before the first stage, gait.weights
    stages: List[DrawStage] = field(default_factory=list)

    @property
    def display_name(self) -> str:
        return self.label or self.name.replace("_", " ").capitalize()

    @property
    def is_set(self) -> bool:
        """Several gaits trained as one policy (even a set of one keeps the set's observation slot)."""
        return bool(self.gaits)

    @property
    def has_reference(self) -> bool:
        """Some gait of this config (itself or a member) has a contact sequence to match."""
        return any(m.sequence for m in (self.members if self.is_set else [self]))

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[A-Za-z0-9_-]+", self.name):
            # the name goes into file names (figures, animations, evaluation records)
            raise ConfigError(f"gait.name: letters, digits, '_' and '-' only, got {self.name!r}")
        one_of("gait", self, "mode", ("free", "clocked"))
        if isinstance(self.adaptive, dict):
            self.adaptive = AdaptiveDrawConfig(**self.adaptive)
        if self.adaptive.enabled and not self.gaits:
            raise ConfigError("gait.adaptive.goal: an adaptive draw is for a gait set (gait.gaits); this gait is one sequence")
        self.stages = [DrawStage(**st) if isinstance(st, dict) else st for st in self.stages]
        if self.stages and not self.gaits:
            raise ConfigError("gait.stages: a staged draw is for a gait set (gait.gaits); this gait is one sequence")
        if self.gaits:
            self._check_set()
            return
        if self.members:
            raise ConfigError("gait.members: filled from gait.gaits when a run is composed; gait.gaits is empty")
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

    def _check_set(self) -> None:
        if self.sequence:
            raise ConfigError("gait.sequence: a gait set (gait.gaits) takes its sequences from its members; leave it empty")
        if len(set(self.gaits)) != len(self.gaits):
            raise ConfigError(f"gait.gaits: a gait is listed twice in {list(self.gaits)}")
        if self.weights:
            self._check_weights("gait.weights", self.weights)
        last = -1
        for i, st in enumerate(self.stages):
            if not isinstance(st.from_iteration, int) or st.from_iteration <= last:
                raise ConfigError(f"gait.stages[{i}].from_iteration: iterations must rise from 0, got {st.from_iteration}")
            last = st.from_iteration
            self._check_weights(f"gait.stages[{i}].weights", st.weights)
        if self.stages and self.adaptive.enabled:
            raise ConfigError("gait.stages: a staged draw and an adaptive one (gait.adaptive.goal) are two curricula; "
                              "choose one")
        members = [m if isinstance(m, GaitConfig) else GaitConfig(**m) for m in self.members]
        for i, m in enumerate(members):
            if m.gaits:
                raise ConfigError(f"gait.gaits[{i}]: {m.name!r} is itself a gait set; a set's members are single gaits")
        modes = {m.mode for m in members if m.sequence}
        if len(modes) > 1:
            raise ConfigError(f"gait.gaits: members tracked in different modes {sorted(modes)}; one policy reads "
                              "one kind of gait slot")
        if modes and modes != {self.mode}:
            raise ConfigError(f"gait.mode: {self.mode!r}, but the set's members are tracked {modes.pop()!r}")
        self.members = members

    def _check_weights(self, field_name: str, weights: List[float]) -> None:
        """A draw's weights: one per entry of gait.gaits, non-negative, not all zero."""
        if len(weights) != len(self.gaits):
            raise ConfigError(f"{field_name}: one weight per entry of gait.gaits ({len(self.gaits)}), got {len(weights)}")
        if any(not w >= 0 for w in weights) or sum(weights) <= 0:
            raise ConfigError(f"{field_name}: non-negative, not all zero, got {list(weights)}")

    @property
    def draw_weights(self) -> List[float]:
        """Each member's probability at an episode start (before any stage)."""
        w = list(self.weights) or [1.0] * len(self.gaits)
        return [x / sum(w) for x in w]

    def draw_weights_at(self, iteration: int) -> List[float]:
        """Each member's probability at an episode start during training iteration `iteration`."""
        stage = next((st for st in reversed(self.stages) if st.from_iteration <= iteration), None)
        if stage is None:
            return self.draw_weights
        return [x / sum(stage.weights) for x in stage.weights]
