"""Episode aborts (Section 3.4) as pure functions over batched arrays (numpy or torch, gait_sweep.sim.arrays).

Each abort is declared once, in ABORTS: its name (what configs list), its equation, its function and
the thresholds it reads, each with its default (gait_sweep.config.ConstraintsConfig is built from these
declarations). A function takes the batched AbortState and its thresholds and returns a bool per env:
True where the episode must end. An abort is a termination (no bootstrapping); running out of
time is a time-out, handled by the env. Which aborts a run uses is data (conf/constraints/*.yaml for
training, `eval.aborts` for the final measurement), following the paper's footnotes:

    abort            eq.  soft (1)  hard (2)  final evaluation (3)
    wrong_contact    16   yes       yes       yes
    height           17   yes       yes       yes
    yaw_60           18   yes       -         yes
    yaw_40           19   -         yes       -
    corridor         20   -         yes       -
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from gait_sweep.sim.arrays import Array, namespace


@dataclass
class AbortState:
    non_foot_contact: Array  # (N,) bool: a body other than a foot touched the floor in this step
    base_height: Array  # (N,)
    base_height_init: float
    base_xy: Array  # (N, 2) base position relative to where the episode started, start frame
    yaw: Array  # (N,) rad, relative to the start heading


def wrong_contact(s: AbortState) -> Array:
    """Eq. 16: abort when an object outside the allowed set (the feet) touches the ground."""
    return s.non_foot_contact


def exceeding_height(s: AbortState, height_below: float, height_above: float) -> Array:
    """Eq. 17: abort unless p_init - 0.2 < p_z < p_init + 0.1."""
    lo = s.base_height_init - height_below
    hi = s.base_height_init + height_above
    return ~((s.base_height > lo) & (s.base_height < hi))


def exceeding_yaw(yaw: Array, limit_deg: float) -> Array:
    """Eq. 18/19: abort unless |theta_z| < limit."""
    return ~(namespace(yaw).abs(yaw) < math.radians(limit_deg))


def exceeding_yaw_60(s: AbortState) -> Array:
    """Eq. 18 (soft training and the final evaluation): |yaw| must stay below 60 degrees."""
    return exceeding_yaw(s.yaw, 60.0)


def exceeding_yaw_40(s: AbortState) -> Array:
    """Eq. 19 (hard training): |yaw| must stay below 40 degrees."""
    return exceeding_yaw(s.yaw, 40.0)


def exceeding_xy(s: AbortState, corridor_x_min: float, corridor_y_max: float) -> Array:
    """Eq. 20 (hard training): abort when x < -0.3 m (running backwards) or |y| > 0.1 m (leaving the
    straight-line corridor), both relative to the episode's start."""
    return (s.base_xy[:, 0] < corridor_x_min) | (namespace(s.base_xy).abs(s.base_xy[:, 1]) > corridor_y_max)


@dataclass(frozen=True)
class Threshold:
    """A value an abort reads from the constraint set: a field of ConstraintsConfig."""

    name: str
    default: float
    doc: str


@dataclass(frozen=True)
class Abort:
    """One abort of Section 3.4: the name configs list, its equation, its function, its thresholds."""

    name: str
    equation: int
    fn: Callable[..., Array]  # fn(AbortState, **{threshold: value}) -> (N,) bool
    thresholds: tuple[Threshold, ...] = ()


ABORTS: dict[str, Abort] = {a.name: a for a in (
    Abort("wrong_contact", 16, wrong_contact),
    Abort("height", 17, exceeding_height, (Threshold("height_below", 0.2, "m below the initial base height"),
                                           Threshold("height_above", 0.1, "m above it"))),
    Abort("yaw_60", 18, exceeding_yaw_60),
    Abort("yaw_40", 19, exceeding_yaw_40),
    Abort("corridor", 20, exceeding_xy,
          (Threshold("corridor_x_min", -0.3, "m, no further back than this from the start"),
           Threshold("corridor_y_max", 0.1, "m, no further sideways than this from the start line"))),
)}


def evaluate_aborts(cfg: Any, s: AbortState) -> dict[str, Array]:
    """Each abort `cfg.aborts` lists (cfg: a ConstraintsConfig), with its thresholds read from cfg."""
    out = {}
    for name in cfg.aborts:
        abort = ABORTS[name]
        out[name] = abort.fn(s, **{t.name: getattr(cfg, t.name) for t in abort.thresholds})
    return out
