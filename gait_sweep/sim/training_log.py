"""The training metrics a GaitEnv hands rsl-rl's logger each step (extras["log"]): tracking, gait match,
per-gait metrics of a gait set, the curriculum and the episode sums of the envs that ended."""

from __future__ import annotations

import torch

from gait_sweep.mdp.geometry import squared_norm
from gait_sweep.mdp.rewards import Signals
from gait_sweep.sim.arrays import Array


class TrainingLog:
    """GaitEnv's logging side (a mixin: pure reads of the env's state)."""

    def _mean(self, x: Array) -> float | torch.Tensor:
        """A logged mean: a float on the host, a 0-d tensor on a device (rsl-rl's logger averages those
        at the iteration's end, so a step does not wait for the device to log)."""
        xp = self.arrays.xp
        mean = xp.mean(xp.astype(x, xp.float64))
        return mean if self.arrays.is_torch else float(mean)

    def _log(self, done: Array, aborts: dict[str, Array], s: Signals) -> dict:
        xp, mean = self.arrays.xp, self._mean
        log: dict[str, float | torch.Tensor] = {
            "Metrics/lin_vel_error": mean(xp.sqrt(squared_norm((s.base_lin_vel - s.lin_vel_cmd)[:, :2]))),
            "Metrics/forward_speed": mean(s.base_lin_vel[:, 0]),
        }
        if self.gait.enabled:
            log["Metrics/gait_match"] = mean(self.gait_match)
        if self.cfg.gait.is_set:
            log.update(self._log_per_gait(done, s))
        log["Metrics/physics_blowups_total"] = float(self.blowups_total)
        log.update(self.actuation.log())
        if self.cfg.env.command.curriculum.enabled:
            log["Curriculum/vx_max"] = float(self.commands.vx_max)
            if self.commands.judged is not None:  # what the last window's promotion decision saw
                log["Curriculum/tracking_ratio"], log["Curriculum/gait_match"] = self.commands.judged
        if xp.any(done):
            for name, sums in self.episode_sums.items():
                log[f"Episode_Reward/{name}"] = mean(sums[done])
            for name, hit in aborts.items():
                log[f"Episode_Termination/{name}"] = mean(hit[done])
        return log

    def _log_per_gait(self, done: Array, s: Signals) -> dict[str, float | torch.Tensor]:
        """A gait set's metrics per member, so that a gait that lags shows: gait match and velocity error
        over the envs on it this step, the length of its episodes that ended this step, and (adaptive
        draw) its probability at the next episode start."""
        xp, mean = self.arrays.xp, self._mean
        member = self.gait.member
        share = self.gait.draw_probabilities() if self.gait.adaptive.enabled else None
        err = xp.sqrt(squared_norm((s.base_lin_vel - s.lin_vel_cmd)[:, :2]))
        ep_s = self._episode_time(self._episode_steps())
        log: dict[str, float | torch.Tensor] = {}
        for g, name in enumerate(self.gait.names):
            on = member == g
            if not xp.any(on):
                continue
            if self.gait.lengths[g] > 0:
                log[f"Gait/{name}/gait_match"] = mean(self.gait_match[on])
            log[f"Gait/{name}/lin_vel_error"] = mean(err[on])
            if xp.any(on & done):
                log[f"Gait/{name}/episode_length_s"] = mean(ep_s[on & done])
            if share is not None:
                log[f"Gait/{name}/draw_share"] = float(share[g])
        return log
