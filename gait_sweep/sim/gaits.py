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

Per-env state lives in the env's kind of array (gait_sweep.sim.arrays: numpy on the host, or torch on the
warp backend's device); what is per member (a handful of gaits: their lengths, the draw) stays on the
host.

The observation's gait-reference slot (`observation()`) carries the desired set and the next one
(4 + 4 values, 0/1) and, free: the fraction of `max_state_s` spent in the state; clocked: sin and cos
of the stride phase.
"""

from __future__ import annotations

import numpy as np

from gait_sweep.config import LEGS, GaitConfig
from gait_sweep.sim.arrays import Array, Arrays


def reference_width(gait: GaitConfig) -> int:
    """Values in the observation's gait-reference slot for this gait config: 8 (the desired set and the
    next one) plus 1 (free: time in state) or 2 (clocked: phase sin, cos); 0 without a reference gait.
    A set always keeps its slot, so a set's policy can be run on `none` too."""
    members = list(gait.members) if gait.is_set else [gait]
    if not gait.is_set and not any(m.sequence for m in members):
        return 0
    mode = next((m.mode for m in members if m.sequence), gait.mode)
    return 8 + (1 if mode == "free" else 2)


def contact_masks(sequence: list[list[str]]) -> np.ndarray:
    """(K, 4) bool: row k holds state k's contact set over LEGS (LF RF LH RH)."""
    masks = np.zeros((len(sequence), len(LEGS)), dtype=bool)
    for k, entry in enumerate(sequence):
        for leg in entry:
            masks[k, LEGS.index(leg)] = True
    return masks


class GaitTracker:
    """Per-env position in the reference sequence (both modes); see the module docstring.

    A gait set (gait.gaits, one policy for several gaits) gives every env its own member: the members'
    sequences are padded into one (G, K_max, 4) table and each env indexes its row, so envs on
    different gaits advance independently in the same array operations. An env on `none` (an empty
    sequence) never matches, never pays r_gg and sees a zero gait slot. `reset(ids)` draws new members
    at episode starts (by gait.weights, times each member's shortfall under gait.adaptive);
    `pin(member)` fixes each env's member (evaluation).
    """

    def __init__(self, gait: GaitConfig, num_envs: int, dt: float, rng: np.random.Generator | None = None,
                 arrays: Arrays | None = None):
        self.cfg = gait
        self.arrays = a = arrays or Arrays.host()
        xp = a.xp
        self.members = list(gait.members) if gait.is_set else [gait]
        self.names = [m.name for m in self.members]
        lengths = [len(m.sequence) for m in self.members]
        table = np.zeros((len(self.members), max(max(lengths), 1), len(LEGS)), dtype=bool)
        for g, m in enumerate(self.members):
            table[g, :lengths[g]] = contact_masks(m.sequence)
        # per member, on the host (reports and the draw read them)
        self.lengths = np.asarray(lengths, dtype=np.int64)
        self.max_skip = np.asarray([m.max_skip for m in self.members], dtype=np.int64)
        self.mode = next((m.mode for m in self.members if m.sequence), gait.mode)
        self.weights = np.asarray(gait.draw_weights) if gait.is_set else np.ones(1)
        self.adaptive = gait.adaptive
        # each member's running gait match over training steps (NaN until an env has run it)
        self.running_match = np.full(len(self.members), np.nan)
        self.rng = rng or np.random.default_rng(0)
        self.dt = dt
        # per member, where the per-env state is (indexed by each env's member every step)
        self.table = a.asarray(table)
        self._lengths = a.asarray(self.lengths)
        self._max_skip = a.asarray(self.max_skip)
        self._max_state_s = a.asarray([m.max_state_s for m in self.members], dtype=xp.float64)
        self._period_s = a.asarray([m.period_s for m in self.members], dtype=xp.float64)
        self._member_ids = a.asarray(np.arange(len(self.members)))
        # the observation's gait-slot width (0: no reference gait), fixed by the config (reference_width)
        self.observation_dim = reference_width(gait)
        self.member = a.zeros(num_envs, dtype=xp.int64)  # each env's gait (index into members)
        self.pinned: Array | None = None
        self.index = a.zeros(num_envs, dtype=xp.int64)  # current (desired) state
        self.time_in_state = a.zeros(num_envs)  # s since the tracker entered the current state (free)
        self.steps = a.zeros(num_envs, dtype=xp.int64)  # policy steps since reset (clocked phase)
        self.advances = a.zeros(num_envs, dtype=xp.int64)  # state changes since reset
        self.matched = a.zeros(num_envs, dtype=xp.int64)  # policy steps on the desired set since reset

    @property
    def enabled(self) -> bool:
        """Some env has a reference gait (a set always keeps its gait slot)."""
        return self.observation_dim > 0

    def set_iteration(self, iteration: int) -> None:
        """Training iteration `iteration` begins: a staged draw (gait.stages) takes its weights."""
        if self.cfg.is_set:
            self.weights = np.asarray(self.cfg.draw_weights_at(iteration))

    def pin(self, member) -> None:
        """Fix each env's gait (N,) member indices, now and across resets (evaluation)."""
        self.pinned = self.arrays.asarray(self.arrays.to_numpy(member), dtype=self.arrays.xp.int64)
        self.member[:] = self.pinned

    def reset(self, ids: Array) -> None:
        """Episode starts for the envs `ids` (indices, in the env's kind of array)."""
        for buf in (self.index, self.time_in_state, self.steps, self.advances, self.matched):
            buf[ids] = 0
        if self.pinned is not None:
            self.member[ids] = self.pinned[ids]
        elif len(self.members) > 1:  # a set draws each new episode's gait; a single gait draws nothing
            draw = self.rng.choice(len(self.members), size=len(ids), p=self.draw_probabilities())
            self.member[ids] = self.arrays.asarray(draw, dtype=self.arrays.xp.int64)

    def draw_probabilities(self) -> np.ndarray:
        """(G,) each member's probability at an episode start: gait.weights, times each member's
        shortfall clip(1 - match / goal, floor, 1) under an adaptive draw (gait.adaptive)."""
        if not self.adaptive.enabled:
            return self.weights
        ref = self.lengths > 0
        factor = np.clip(1.0 - self.running_match / self.adaptive.goal, self.adaptive.floor, 1.0)
        factor = np.where(np.isnan(factor), 1.0, factor)  # a member not yet run counts as untrained
        if ref.any():
            factor = np.where(ref, factor, factor[ref].mean())  # none: no match to measure
        w = self.weights * factor
        return w / w.sum()

    def episode_match(self) -> Array:
        """(N,) the share of each env's policy steps since its reset on the desired contact set."""
        xp = self.arrays.xp
        return xp.astype(self.matched, xp.float64) / xp.astype(xp.maximum(self.steps, 1), xp.float64)

    def _follow(self, match: Array) -> None:
        """Count this step's match per env, and fold it, per member, into the running match that the
        adaptive draw reads."""
        self.matched += self.arrays.xp.astype(match, self.arrays.xp.int64)
        if not self.adaptive.enabled or self.pinned is not None:  # evaluation's pinned draw learns nothing
            return
        xp = self.arrays.xp
        # envs per member and matches per member, as sums over a one-hot (N, G): G is a handful
        on_member = self.member[:, None] == self._member_ids[None, :]
        on = self.arrays.to_numpy(xp.sum(xp.astype(on_member, xp.float64), axis=0))
        hits = self.arrays.to_numpy(xp.sum(xp.astype(on_member & match[:, None], xp.float64), axis=0))
        seen = on > 0
        mean = hits[seen] / on[seen]
        old = self.running_match[seen]
        self.running_match[seen] = np.where(np.isnan(old), mean, old + self.adaptive.rate * (mean - old))

    def _length(self) -> Array:
        return self._lengths[self.member]

    def has_reference(self) -> Array:
        """(N,) bool: the env runs a reference gait (False on `none`), parked or not."""
        if not self.enabled:
            return self.arrays.zeros(len(self.member), dtype=self.arrays.xp.bool)
        return self._length() > 0

    def phase(self) -> Array:
        """Clocked mode's stride phase in [0, 1)."""
        # 1e-9: k dt / period is inexact
        xp = self.arrays.xp  # float64 before the product: torch would take int64 x float to float32
        return xp.remainder(xp.astype(self.steps, xp.float64) * self.dt / self._period_s[self.member] + 1e-9, 1.0)

    def _clocked_index(self) -> Array:
        """(N,) the state a fixed stride of period_s puts each env in: state k of K during [k/K, (k+1)/K)."""
        xp = self.arrays.xp
        length = self._length()
        return xp.astype(xp.floor(self.phase() * length), xp.int64) % xp.maximum(length, 1)

    def reference(self) -> Array:
        """(N, 4) bool: the contact set of the sequence stepped through at each member's period_s from
        the episode's start, whatever the mode (the fading prior's reference motion follows it)."""
        return self.table[self.member, self._clocked_index()]

    def desired(self) -> Array:
        """(N, 4) bool: each env's desired contact set (none for an env without a reference)."""
        return self.table[self.member, self.index]

    def next_desired(self) -> Array:
        """(N, 4) bool: the set after each env's desired one in its sequence (none without a reference)."""
        return self.table[self.member, (self.index + 1) % self.arrays.xp.maximum(self._length(), 1)]

    def update(self, contact: Array) -> tuple[Array, Array]:
        """Advance on the measured contact set (N, 4) bool (after one policy step).

        Returns (match, live), both (N,) bool: measured set = desired set, and r_gg may pay (the env
        has a gait and, free mode, its tracker has not been parked beyond max_state_s).
        """
        xp, n = self.arrays.xp, contact.shape[0]
        if not self.enabled:
            no = self.arrays.zeros(n, dtype=xp.bool)
            return no, self.arrays.copy(no)
        self.steps += 1
        length = self._length()
        has = length > 0
        k = xp.maximum(length, 1)  # an env without a reference stays in its (empty) state 0
        if self.mode == "clocked":
            new_index = self._clocked_index()
            self.advances += xp.astype(new_index != self.index, xp.int64)
            self.index = new_index
            match = has & xp.all(contact == self.desired(), axis=1)
            self._follow(match)
            return match, self.arrays.copy(has)
        advanced = self.arrays.zeros(n, dtype=xp.bool)
        skip = self._max_skip[self.member]
        for j in range(1, 2 + int(self.max_skip.max())):  # a handful of candidates, each vectorised over envs
            candidate = (self.index + j) % k
            hit = ~advanced & has & (j <= 1 + skip) & xp.all(contact == self.table[self.member, candidate], axis=1)
            self.index[hit] = candidate[hit]
            advanced |= hit
        self.advances += xp.astype(advanced, xp.int64)
        self.time_in_state = xp.where(advanced, 0.0, self.time_in_state + self.dt)
        match = has & xp.all(contact == self.desired(), axis=1)
        live = has & (self.time_in_state <= self._max_state_s[self.member] + 1e-9)  # sums of dt are inexact
        self._follow(match)
        return match, live

    def observation(self) -> Array:
        """(N, observation_dim) float: the gait-reference slot of the policy observation (zero for an
        env without a reference)."""
        xp, n = self.arrays.xp, self.index.shape[0]
        if not self.enabled:
            return self.arrays.zeros((n, 0))
        length = self._length()
        now = xp.astype(self.desired(), xp.float64)
        nxt = xp.astype(self.next_desired(), xp.float64)
        if self.mode == "clocked":
            angle = 2.0 * np.pi * self.phase()
            extra = xp.stack([xp.sin(angle), xp.cos(angle)], axis=1)
        else:
            extra = xp.minimum(self.time_in_state / self._max_state_s[self.member], 1.0)[:, None]
        extra = xp.where((length > 0)[:, None], extra, 0.0)
        return xp.concat([now, nxt, extra], axis=1)
