"""What an evaluation and a checkpoint selection produce, as typed records: eval.json and
selection.json are these records written by `to_json` and read back by `from_json`, so their shape
is defined here once (gait_sweep.run.rundir reads and writes the files).

Files written before a field existed read back with that field's default; a file that does not have
the shape raises OutcomeError naming the file and the missing or malformed key.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from typing import Any

import numpy as np

from gait_sweep.config import EvalConfig

STOOD_FRACTION = EvalConfig().min_speed_fraction  # records that predate eval.min_speed_fraction


class OutcomeError(ValueError):
    """An eval.json or selection.json that does not have the record's shape."""


@dataclass(frozen=True)
class EpisodeResult:
    """One evaluated episode (one env at one command), up to its end or its abort."""

    aborted: bool
    abort_time_s: float | None  # None: ran the full duration
    abort_reason: str  # the aborts that fired, comma-separated ("" if none)
    time_s: float  # how long it ran
    mean_forward_speed: float  # m/s, base-frame vx averaged over the policy steps it ran
    mean_tracking_error: float  # m/s, |v_xy - v_cmd,xy| averaged likewise
    gait_match: float  # fraction of policy steps in the desired contact set (0 without a gait)
    distance_m: float  # horizontal distance from the start
    energy_j: dict[str, float]  # per energy definition (gait_sweep.mdp.energy.ENERGY_DEFINITIONS)
    cot: dict[str, float | None]  # per definition; None: travelled less than min_distance_m
    duty_factor: list[float]  # per leg LF RF LH RH: fraction of steps in stance
    stride_frequency_hz: float  # touchdowns per second, averaged over the legs
    # the gait its footfalls name (Hildebrand's scheme, gait_sweep.mdp.footfall.Footfall as a dict: gait,
    # duty_factor, stride_s, phase, regularity); None in files written before it was measured
    footfall: dict[str, Any] | None = None

    @property
    def runs_gait(self) -> str | None:
        return self.footfall["gait"] if self.footfall else None


@dataclass(frozen=True)
class CommandResult:
    """All episodes at one evaluation command, with their means."""

    command: list[float]  # vx, vy, yaw rate
    episodes: int
    success: int  # episodes that ran the full duration
    aborted: int
    mean_forward_speed: float
    mean_tracking_error: float
    survived_fraction: float  # mean fraction of the duration the episodes ran
    abort_times_s: list[float]
    abort_reasons: list[str]
    distance_m: float
    energy_j: dict[str, float]
    cot: dict[str, float | None]  # mean over the episodes where defined
    duty_factor: list[float]
    stride_frequency_hz: float
    footfall_order: list[str]  # the first episode's last contact sets, e.g. ["LF+RH", "RF+LH"]
    contact_diagram: list[str]  # the first episode's last second, one text row per leg
    runs: list[EpisodeResult]
    gait_match: float | None = None  # runs with a reference gait only
    gait: str | None = None  # a gait set's member these episodes followed; None: the run's own gait

    @property
    def vx(self) -> float:
        return float(self.command[0])

    def named_gaits(self) -> dict[str, int]:
        """How many of the episodes' footfalls name each gait (gait_sweep.mdp.footfall), most first."""
        names = [r.runs_gait for r in self.runs if r.runs_gait is not None]
        return {n: names.count(n) for n in sorted(set(names), key=lambda n: (-names.count(n), n))}

    @property
    def ran_full(self) -> bool:
        """Every episode ran the full duration."""
        return self.success == self.episodes

    def tracked(self, min_speed_fraction: float) -> list[EpisodeResult]:
        """The successes: the episodes that ran the full duration and did not stand (`stood`)."""
        return [r for r in self.runs if not r.aborted and not stood(False, r.mean_forward_speed, self.vx,
                                                                        min_speed_fraction)]

    def tracked_cot(self, energy: str, min_speed_fraction: float) -> float | None:
        """The CoT the tables give this command: the mean over its successes where defined. A fall's CoT is
        a start's energy over a short distance, so it is left out rather than averaged in."""
        cots = [r.cot[energy] for r in self.tracked(min_speed_fraction) if r.cot[energy] is not None]
        return float(np.mean(cots)) if cots else None


@dataclass(frozen=True)
class EvalResult:
    """A checkpoint's evaluation (Section 5): every eval command, under the final-evaluation aborts."""

    checkpoint: str
    duration_s: float
    aborts: list[str]
    gait: str
    gait_sequence: list[list[str]]
    mass_kg: float
    energy_definitions: list[str]
    energy_default: str  # the definition the tables use (eval.energy)
    min_distance_m: float  # below it an episode has no CoT
    mcap: str | None  # the per-step log's file name, beside the record
    commands: list[CommandResult]
    mcap_messages: int | None = None
    mcap_logging_s: float | None = None
    # the physics the episodes ran at (eval.physics_timestep, or the training's); None in older files
    physics_timestep: float | None = None
    decimation: int | None = None
    standstill_first: bool | None = None  # each command's first episode started from the exact stance
    min_speed_fraction: float | None = None  # below it a full-length run "stood" (eval.min_speed_fraction)

    def at(self, vx: float, gait: str | None = None) -> CommandResult | None:
        """The result at forward command vx (the first such command; of that member of a gait set), if
        evaluated."""
        return next((c for c in self.commands if abs(c.vx - vx) < 1e-9 and (gait is None or c.gait == gait)), None)

    @property
    def gaits(self) -> list[str]:
        """The gaits evaluated: a gait set's members in their order, else the run's own gait."""
        named = list(dict.fromkeys(c.gait for c in self.commands if c.gait is not None))
        return named or [self.gait]

    @property
    def speed_fraction(self) -> float:
        """Below this fraction of its command a full-length run stood: the file's, else the default's."""
        return STOOD_FRACTION if self.min_speed_fraction is None else self.min_speed_fraction

    @property
    def commands_run_full(self) -> int:
        return sum(c.ran_full for c in self.commands)


@dataclass(frozen=True)
class ScoredCommand:
    command: list[float]
    mean_forward_speed: float
    survived_fraction: float
    abort_reasons: list[str]
    gait_match: float | None = None


@dataclass(frozen=True)
class ScoredCheckpoint:
    checkpoint: str  # file name in the run directory
    score: float
    commands: list[ScoredCommand]


@dataclass(frozen=True)
class Selection:
    """Which checkpoint a run's evaluation uses, and why (gait_sweep.run.selection)."""

    criterion: str  # eval.select.criterion
    duration_s: float  # per command while scoring
    scored: list[ScoredCheckpoint]
    description: str
    chosen: str  # file name in the run directory
    score: float | None = None  # the chosen one's (criterion "score")
    skipped: list[str] | None = None  # checkpoints that could not be loaded, each with the reason
    config_hash: str | None = None  # the run's (run.json) when it was made; None in files from before


def to_json(record: Any) -> dict:
    """The record as the JSON object its file holds; optional fields that are unset are left out."""
    out = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if value is None and f.default is None:
            continue
        if isinstance(value, list):
            value = [to_json(v) if dataclasses.is_dataclass(v) else v for v in value]
        out[f.name] = value
    return out


def _nested(cls: type, name: str) -> type | None:
    """The record type of a field annotated list[<record>] (e.g. EvalResult.commands), else None."""
    hint = typing.get_type_hints(cls)[name]
    args = typing.get_args(hint) if typing.get_origin(hint) is list else ()
    return args[0] if args and dataclasses.is_dataclass(args[0]) else None


def from_json(cls: type, data: Any, where: str = "") -> Any:
    """Build `cls` from its JSON object; `where` (a file name) prefixes any error."""
    path = where or cls.__name__
    if not isinstance(data, dict):
        raise OutcomeError(f"{path}: expected an object, got {type(data).__name__}")
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise OutcomeError(f"{path}: missing key '{f.name}'")
            continue
        value = data[f.name]
        nested = _nested(cls, f.name)
        if nested is not None:
            if not isinstance(value, list):
                raise OutcomeError(f"{path}: '{f.name}' must be a list")
            value = [from_json(nested, v, f"{path}: {f.name}[{i}]") for i, v in enumerate(value)]
        kwargs[f.name] = value
    return cls(**kwargs)


def stood(aborted, speed, command, fraction: float = STOOD_FRACTION):
    """Ran the full duration but slower than `fraction` of a forward command, elementwise; 0: never. Such a
    run did not track its command: no success and no CoT."""
    slow = (np.asarray(speed, dtype=float) < fraction * np.asarray(command, dtype=float)) & (fraction > 0)
    return ~np.asarray(aborted, dtype=bool) & slow


def command_label(cmd) -> str:
    """A command (vx, vy, yaw rate) for display, e.g. "{3, 0, 0}"; never parsed back."""
    return "{" + ", ".join(f"{float(x):g}" for x in cmd) + "}"
