"""Episode aborts (Section 3.4) as pure functions over batched arrays.

Each abort takes the batched AbortState and the constraint set's thresholds and returns a bool per
env: True where the episode must end. An abort is a termination (no bootstrapping); running out of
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

from dataclasses import dataclass
from typing import Callable

import numpy as np

from gait_sweep.config import ConstraintsConfig


@dataclass
class AbortState:
    non_foot_contact: np.ndarray  # (N,) bool: a body other than a foot touched the floor in this step
    base_height: np.ndarray  # (N,)
    base_height_init: float
    base_xy: np.ndarray  # (N, 2) base position relative to where the episode started, start frame
    yaw: np.ndarray  # (N,) rad, relative to the start heading


def wrong_contact(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 16: abort when an object outside the allowed set (the feet) touches the ground."""
    return s.non_foot_contact


def exceeding_height(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 17: abort unless p_init - 0.2 < p_z < p_init + 0.1."""
    lo = s.base_height_init - c.height_below
    hi = s.base_height_init + c.height_above
    return ~((s.base_height > lo) & (s.base_height < hi))


def exceeding_yaw(yaw: np.ndarray, limit_deg: float) -> np.ndarray:
    """Eq. 18/19: abort unless |theta_z| < limit."""
    return ~(np.abs(yaw) < np.deg2rad(limit_deg))


def exceeding_yaw_60(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 18 (soft training and the final evaluation): |yaw| must stay below 60 degrees."""
    return exceeding_yaw(s.yaw, 60.0)


def exceeding_yaw_40(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 19 (hard training): |yaw| must stay below 40 degrees."""
    return exceeding_yaw(s.yaw, 40.0)


def exceeding_xy(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 20 (hard training): abort when x < -0.3 m (running backwards) or |y| > 0.1 m (leaving the
    straight-line corridor), both relative to the episode's start."""
    return (s.base_xy[:, 0] < c.corridor_x_min) | (np.abs(s.base_xy[:, 1]) > c.corridor_y_max)


ABORTS: dict[str, Callable[[AbortState, ConstraintsConfig], np.ndarray]] = {
    "wrong_contact": wrong_contact,
    "height": exceeding_height,
    "yaw_60": exceeding_yaw_60,
    "yaw_40": exceeding_yaw_40,
    "corridor": exceeding_xy,
}


def evaluate_aborts(cfg: ConstraintsConfig, s: AbortState) -> dict[str, np.ndarray]:
    return {name: ABORTS[name](s, cfg) for name in cfg.aborts}
