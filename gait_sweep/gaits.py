"""Reference gaits as cyclic sequences of foot-ground contact sets, and the trackers behind r_gg (eq. 15).

A gait is data (conf/gait/*.yaml): an ordered, cyclic list of contact sets over the legs LF RF LH RH.
The env keeps one tracker for all envs; each step it is given the measured contact set (N, 4) and
returns, per env, whether the measured set equals the desired one and whether r_gg pays for it.

free (the paper's timing-free mode, the default)
    The desired set is the tracker's current state. The tracker advances when the measured set equals
    the next state; with `max_skip` = s it also advances when the measured set equals one of the s
    states after that (the nearest match wins). Sets that are in none of those states (the overlaps
    and flights between beats) do not move it: the order is enforced, the timing is the policy's.
    Guard against parking: after `max_state_s` in one state, r_gg stops paying until the tracker
    advances, so holding a pose never pays for longer than that.
clocked (for comparison)
    The desired state follows a fixed stride period: state k of K during phase [k/K, (k+1)/K).

The observation's gait-reference slot (`observation()`) carries the desired set and the next one
(4 + 4 values, 0/1) and, free: the fraction of `max_state_s` spent in the state; clocked: sin and cos
of the stride phase.
"""

from __future__ import annotations

import numpy as np

from gait_sweep.config import LEGS, GaitConfig


def contact_masks(sequence: list[list[str]]) -> np.ndarray:
    """(K, 4) bool: row k holds state k's contact set over LEGS (LF RF LH RH)."""
    masks = np.zeros((len(sequence), len(LEGS)), dtype=bool)
    for k, entry in enumerate(sequence):
        for leg in entry:
            masks[k, LEGS.index(leg)] = True
    return masks


class GaitTracker:
    """Per-env position in the reference sequence (both modes); see the module docstring."""

    def __init__(self, gait: GaitConfig, num_envs: int, dt: float):
        self.cfg = gait
        self.states = contact_masks(gait.sequence)
        self.num_states = len(self.states)
        self.dt = dt
        self.index = np.zeros(num_envs, dtype=np.int64)  # current (desired) state
        self.time_in_state = np.zeros(num_envs)  # s since the tracker entered the current state (free)
        self.steps = np.zeros(num_envs, dtype=np.int64)  # policy steps since reset (clocked phase)
        self.advances = np.zeros(num_envs, dtype=np.int64)  # state changes since reset

    @property
    def enabled(self) -> bool:
        return self.num_states > 0

    @property
    def observation_dim(self) -> int:
        if not self.enabled:
            return 0
        return 8 + (1 if self.cfg.mode == "free" else 2)

    def reset(self, ids: np.ndarray) -> None:
        for buf in (self.index, self.time_in_state, self.steps, self.advances):
            buf[ids] = 0

    def phase(self) -> np.ndarray:
        """Clocked mode's stride phase in [0, 1)."""
        return np.mod(self.steps * self.dt / self.cfg.period_s + 1e-9, 1.0)  # 1e-9: k dt / period is inexact

    def desired(self) -> np.ndarray:
        """(N, 4) bool: each env's desired contact set."""
        return self.states[self.index]

    def update(self, contact: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance on the measured contact set (N, 4) bool (after one policy step).

        Returns (match, live), both (N,) bool: measured set = desired set, and r_gg may pay (a gait
        is set and, free mode, the tracker has not been parked beyond max_state_s).
        """
        n = contact.shape[0]
        if not self.enabled:
            no = np.zeros(n, dtype=bool)
            return no, no
        self.steps += 1
        if self.cfg.mode == "clocked":
            new_index = np.floor(self.phase() * self.num_states).astype(np.int64) % self.num_states
            self.advances += new_index != self.index
            self.index = new_index
            match = np.all(contact == self.desired(), axis=1)
            return match, np.ones(n, dtype=bool)
        advanced = np.zeros(n, dtype=bool)
        for j in range(1, 2 + self.cfg.max_skip):  # a handful of candidates, each vectorised over envs
            candidate = (self.index + j) % self.num_states
            hit = ~advanced & np.all(contact == self.states[candidate], axis=1)
            self.index[hit] = candidate[hit]
            advanced |= hit
        self.advances += advanced
        self.time_in_state = np.where(advanced, 0.0, self.time_in_state + self.dt)
        match = np.all(contact == self.desired(), axis=1)
        live = self.time_in_state <= self.cfg.max_state_s + 1e-9  # sums of dt are inexact
        return match, live

    def observation(self) -> np.ndarray:
        """(N, observation_dim) float: the gait-reference slot of the policy observation."""
        n = self.index.shape[0]
        if not self.enabled:
            return np.zeros((n, 0))
        now = self.states[self.index]
        nxt = self.states[(self.index + 1) % self.num_states]
        if self.cfg.mode == "clocked":
            angle = 2.0 * np.pi * self.phase()
            extra = np.stack([np.sin(angle), np.cos(angle)], axis=1)
        else:
            extra = np.minimum(self.time_in_state / self.cfg.max_state_s, 1.0)[:, None]
        return np.concatenate([now, nxt, extra], axis=1).astype(float)
