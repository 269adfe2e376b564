"""Training commands (vx, vy, yaw rate): how they are drawn per episode, and the speed curriculum.

Without a curriculum, vx is uniform in `env.command.vx` or, with `vx_levels`, one of those values
(the evaluation's three speeds can be given as levels so that training sees exactly them). With
`curriculum.enabled`, the top of the vx range starts at `start_max` and is promoted by `step` (up to
the range's top) at the end of each window of one episode length (in policy steps) in which the
episodes that ended earned, on average, more than `threshold` of the lin_vel reward a full-length
episode of perfect tracking would: legged_gym's rule, which grows the range at most once per episode
length, as fast as the policy keeps up. (Checking at every step instead promoted from 1 to 3 m/s
within 20 iterations.) With `gait_threshold`, the same window's episodes must also have matched the
reference gait in that share of their steps on average. vy and yaw rate stay uniform in their ranges.

With `resample_s`, each env also redraws its command within the episode after an interval uniform in
[low, high] seconds, and again after each redraw (`CommandSampler.interval_steps`; the env keeps one
countdown per env).
"""

from __future__ import annotations

import numpy as np

from gait_sweep.config import CommandConfig


def promote(vx_max: float, tracking_ratio: float, cfg: CommandConfig, gait_match: float = 1.0) -> float:
    """The curriculum's update rule: the next top of the vx range after episodes whose mean lin_vel
    sum was `tracking_ratio` of the best possible (1 = perfect tracking for a full episode) and whose
    mean share of steps on the desired contact set was `gait_match`."""
    cur = cfg.curriculum
    if not cur.enabled or tracking_ratio <= cur.threshold or gait_match < cur.gait_threshold:
        return vx_max
    return min(vx_max + cur.step, cfg.vx[1])


class CommandSampler:
    """Draws each new episode's command; keeps the curriculum's current top speed, judged once per
    window of `window_steps` policy steps (the episode length)."""

    def __init__(self, cfg: CommandConfig, window_steps: int = 1):
        self.cfg = cfg
        self.vx_max = cfg.curriculum.start_max if cfg.curriculum.enabled else cfg.vx[1]
        self.levels = np.asarray(cfg.vx_levels, dtype=float)
        self.window_steps = max(1, int(window_steps))
        self._steps = 0
        self._ratio_sum = 0.0
        self._match_sum = 0.0
        self._episodes = 0
        self.judged: tuple[float, float] | None = None  # the last window's mean tracking ratio and gait match

    def sample(self, rng: np.random.Generator, k: int) -> np.ndarray:
        """(k, 3) commands for k episodes."""
        c = self.cfg
        if self.levels.size:
            allowed = self.levels[self.levels <= self.vx_max + 1e-9]
            vx = rng.choice(allowed, size=k)
        else:
            vx = rng.uniform(c.vx[0], self.vx_max, k)
        return np.stack([vx, rng.uniform(*c.vy, k), rng.uniform(*c.yaw_rate, k)], axis=1)

    @property
    def resamples(self) -> bool:
        """Whether commands change within an episode."""
        return bool(self.cfg.resample_s)

    def interval_steps(self, rng: np.random.Generator, k: int, dt: float) -> np.ndarray:
        """(k,) policy steps until each of k envs redraws its command (at least 1)."""
        lo, hi = self.cfg.resample_s
        return np.maximum(1, np.round(rng.uniform(lo, hi, k) / dt)).astype(np.int64)

    def record(self, tracking_ratios: np.ndarray, gait_matches: np.ndarray | None = None) -> None:
        """Called once per policy step with the tracking ratios of the episodes that ended in it
        (possibly none) and their shares of steps on the desired contact set (None: not judged); at
        each window's end the window's means decide a promotion."""
        self._ratio_sum += float(np.sum(tracking_ratios))
        self._match_sum += float(np.sum(gait_matches)) if gait_matches is not None else float(np.size(tracking_ratios))
        self._episodes += int(np.size(tracking_ratios))
        self._steps += 1
        if self._steps % self.window_steps == 0:
            if self._episodes:
                self.judged = (self._ratio_sum / self._episodes, self._match_sum / self._episodes)
                ratio, match = self.judged
                self.vx_max = promote(self.vx_max, ratio, self.cfg, match)
            self._ratio_sum, self._match_sum, self._episodes = 0.0, 0.0, 0
