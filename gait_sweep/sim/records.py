"""Typed records the env hands its observers (evaluation, MCAP logging, benchmarks).

A GaitEnv calls each of its step hooks with one StepRecord per policy step, after rewards and aborts
are computed and before terminated envs are reset, so an aborted env's record still shows the state
that ended it. Arrays are read-only views, valid during the hook call: copy what you keep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gait_sweep.mdp.rewards import Signals


@dataclass(frozen=True)
class PhysicsRecord:
    """The physics sub-steps of the last policy step, (N, decimation, 12) each, read-only views.
    Row k of joint_torque is the actuator torque applied during sub-step k, computed from the state
    before it: row k-1 of joint_position / joint_velocity (for k = 0, the state before the step)."""

    joint_torque: np.ndarray
    joint_position: np.ndarray  # after sub-step k
    joint_velocity: np.ndarray  # after sub-step k
    foot_contact: np.ndarray  # (N, decimation, 4) bool, LF RF LH RH: each foot on the floor after sub-step k


@dataclass(frozen=True)
class StepRecord:
    """One policy step of the observed envs: every env (R = N rows, row i is env i) unless all of the
    env's step hooks named fewer (GaitEnv.add_step_hook); `envs` says whose rows they are. The shapes
    below say N for R."""

    envs: np.ndarray  # (R,) the env id of each row, ascending
    step: np.ndarray  # (N,) policy steps since the episode began, this one included
    time_s: np.ndarray  # (N,) episode time at the end of this step
    command: np.ndarray  # (N, 3) vx, vy, yaw rate
    qpos: np.ndarray  # (N, nq) generalised positions after the step (free joint: x y z, quat w x y z)
    qvel: np.ndarray  # (N, nv) generalised velocities after the step
    ctrl: np.ndarray  # (N, nu) actuator inputs held over the step (torques, or PD targets)
    signals: Signals  # the reward inputs: base-frame velocities, contacts, torques, gait reference
    rewards: dict[str, np.ndarray]  # name -> (N,) weighted reward term of this step
    gait_match: np.ndarray  # (N,) bool, contacts equal the desired set this step
    energy: np.ndarray  # (N, len(ENERGY_DEFINITIONS)) eq. 23 since the episode began
    aborts: dict[str, np.ndarray]  # name -> (N,) bool, the aborts that fired (armed) this step
    foot_force: np.ndarray  # (N, 4, 3) contact force on each foot, contact frame (normal first)
    foot_position: np.ndarray  # (N, 4, 3) foot centres, world frame
    physics: PhysicsRecord

    @property
    def ended(self) -> np.ndarray:
        """(N,) bool: an abort ended the env's episode at this step."""
        out = np.zeros(len(self.step), dtype=bool)
        for hit in self.aborts.values():
            out |= hit
        return out

    def row(self, env: int) -> int:
        """The row that holds env `env`."""
        r = int(np.searchsorted(self.envs, env))
        if r >= len(self.envs) or self.envs[r] != env:
            raise KeyError(f"env {env} is not in this record (it holds envs {self.envs.tolist()})")
        return r

    def abort_names(self, i: int) -> list[str]:
        """The aborts that fired in row i."""
        return [name for name, hit in self.aborts.items() if hit[i]]
