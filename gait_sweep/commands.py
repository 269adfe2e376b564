"""Training commands (vx, vy, yaw rate): how they are drawn per episode, and the speed curriculum.

Without a curriculum, vx is uniform in `env.command.vx` or, with `vx_levels`, one of those values
(the evaluation's three speeds can be given as levels so that training sees exactly them). With
`curriculum.enabled`, the top of the vx range starts at `start_max` and is promoted by `step` (up to
the range's top) each time the episodes that just ended earned, on average, more than `threshold` of
the lin_vel reward a full-length episode of perfect tracking would: legged_gym's rule, which grows the
range only as fast as the policy keeps up. vy and yaw rate stay uniform in their ranges.
"""

from __future__ import annotations

import numpy as np

from gait_sweep.config import CommandConfig


def promote(vx_max: float, tracking_ratio: float, cfg: CommandConfig) -> float:
    """The curriculum's update rule: the next top of the vx range after episodes whose mean lin_vel
    sum was `tracking_ratio` of the best possible (1 = perfect tracking for a full episode)."""
    cur = cfg.curriculum
    if not cur.enabled or tracking_ratio <= cur.threshold:
        return vx_max
    return min(vx_max + cur.step, cfg.vx[1])


class CommandSampler:
    """Draws each new episode's command; keeps the curriculum's current top speed."""

    def __init__(self, cfg: CommandConfig):
        self.cfg = cfg
        self.vx_max = cfg.curriculum.start_max if cfg.curriculum.enabled else cfg.vx[1]
        self.levels = np.asarray(cfg.vx_levels, dtype=float)

    def sample(self, rng: np.random.Generator, k: int) -> np.ndarray:
        """(k, 3) commands for k episodes."""
        c = self.cfg
        if self.levels.size:
            allowed = self.levels[self.levels <= self.vx_max + 1e-9]
            vx = rng.choice(allowed, size=k)
        else:
            vx = rng.uniform(c.vx[0], self.vx_max, k)
        return np.stack([vx, rng.uniform(*c.vy, k), rng.uniform(*c.yaw_rate, k)], axis=1)

    def update(self, tracking_ratio: float) -> None:
        """Called with the mean tracking ratio of the episodes that ended in a step."""
        self.vx_max = promote(self.vx_max, tracking_ratio, self.cfg)
