"""Episode aborts (hard constraints, Section 3.4) as pure functions over batched arrays.

Each returns a bool per env: True where the episode must end. An abort is a termination (no
bootstrapping); running out of time is a time-out, handled by the env.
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


def wrong_contact(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 16: abort when an object outside the allowed set (the feet) touches the ground."""
    return s.non_foot_contact


def exceeding_height(s: AbortState, c: ConstraintsConfig) -> np.ndarray:
    """Eq. 17: abort unless p_init - 0.2 < p_z < p_init + 0.1."""
    lo = s.base_height_init - c.height_below
    hi = s.base_height_init + c.height_above
    return ~((s.base_height > lo) & (s.base_height < hi))


ABORTS: dict[str, Callable[[AbortState, ConstraintsConfig], np.ndarray]] = {
    "wrong_contact": wrong_contact,
    "height": exceeding_height,
}


def check_aborts(cfg: ConstraintsConfig) -> None:
    unknown = [a for a in cfg.aborts if a not in ABORTS]
    if unknown:
        raise KeyError(f"constraints.aborts: unknown abort(s) {unknown}; known: {sorted(ABORTS)}")


def evaluate_aborts(cfg: ConstraintsConfig, s: AbortState) -> dict[str, np.ndarray]:
    return {name: ABORTS[name](s, cfg) for name in cfg.aborts}
