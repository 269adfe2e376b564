"""What observers of a GaitEnv read: step hooks, the last step's record and the physics sub-steps, always
as read-only host numpy arrays (on a device only the rows the hooks name come to the host)."""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
import torch

from gait_sweep.mdp.rewards import Signals
from gait_sweep.sim.arrays import Array
from gait_sweep.sim.observations import N_JOINTS
from gait_sweep.sim.records import PhysicsRecord, StepRecord


def _readonly(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v


class StepObservers:
    """GaitEnv's observer side (a mixin: it reads the env's state, never changes it)."""

    def _init_observers(self) -> None:
        # step hooks (add_step_hook) get a StepRecord after every step, before terminated envs are
        # reset; reset hooks get the ids just reset; before_step runs first in each step (training's
        # iteration clock, which moves the schedules)
        self._step_hooks: list[tuple[Callable, np.ndarray | None]] = []
        self.reset_hooks: list = []
        self.before_step: Callable[[], None] | None = None
        self._record_parts: tuple | None = None  # what last_record is built from, on first read
        self._last_record: StepRecord | None = None

    def host(self, x: Array) -> np.ndarray:
        """A per-env array of this env as a read-only host numpy array (observers read state this way)."""
        return _readonly(self.arrays.to_numpy(x))

    def physics_record(self, envs: np.ndarray | None = None) -> PhysicsRecord:
        """What the physics sub-steps of the last policy step applied and reached (observers' view), of
        every env or of the envs `envs`."""
        qvel_at = self.qvel_slice.start + 6
        h, sub = self._rows_on_host(envs), self._sensor_out
        return PhysicsRecord(
            joint_torque=h(sub[:, :, self.layout.joint_torque]),
            joint_position=h(self._state_out[:, :, self.joint_qpos_slice]),
            joint_velocity=h(self._state_out[:, :, qvel_at:qvel_at + N_JOINTS]),
            # the step's contact rule (GaitEnv._advance_trackers) at every sub-step
            foot_contact=h(sub[:, :, self.layout.foot_contact].reshape(self.num_envs, sub.shape[1], 4, 4)[..., 0] > 0),
        )

    def _rows_on_host(self, envs: np.ndarray | None) -> Callable[[Array], np.ndarray]:
        """x -> read-only host numpy of x's rows `envs` (None: of every row)."""
        if envs is None:
            return self.host
        rows = self.arrays.asarray(envs)
        return lambda x: self.host(x[rows])

    def add_step_hook(self, hook: Callable[[StepRecord], None], envs=None) -> None:
        """Call hook(record) after every step. `envs`: the env ids the hook reads; on a device, while every
        hook names its envs, the record holds only their rows (only those rows come to the host; read
        them with StepRecord.row). None: every env."""
        self._step_hooks.append((hook, None if envs is None else np.asarray(envs, dtype=np.int64)))

    def remove_step_hook(self, hook: Callable[[StepRecord], None]) -> None:
        self._step_hooks = [(h, e) for h, e in self._step_hooks if h != hook]

    def _observed_envs(self) -> np.ndarray | None:
        """The env ids the step hooks read (sorted), or None when one of them reads every env."""
        wanted = [envs for _, envs in self._step_hooks]
        return None if any(e is None for e in wanted) else np.unique(np.concatenate(wanted))

    @property
    def last_record(self) -> StepRecord | None:
        """The last step's StepRecord (host arrays), built on first read: without observers a device
        env copies nothing of it to the host."""
        if self._last_record is None and self._record_parts is not None:
            self._last_record = self._record(*self._record_parts)
        return self._last_record

    def _record(self, ep_len: Array, s: Signals, terms: dict, aborts: dict,
                envs: np.ndarray | None = None) -> StepRecord:
        """The observers' record of the last step: every env's rows, or those of the envs `envs`."""
        L, n, sens, h = self.layout, self.num_envs, self.sensors, self._rows_on_host(envs)
        if self.arrays.is_torch or envs is not None:  # the numpy kind hands every env's signals as they are
            s = dataclasses.replace(s, **{f.name: h(getattr(s, f.name)) for f in dataclasses.fields(s)
                                          if isinstance(getattr(s, f.name), (np.ndarray, torch.Tensor))})
        return StepRecord(
            envs=np.arange(n) if envs is None else envs,
            step=h(ep_len), time_s=h(self._episode_time(ep_len)), command=h(self.command),
            qpos=h(self.qpos), qvel=h(self.qvel), ctrl=h(self._control[:, 0]), signals=s,
            rewards={k: h(v) for k, v in terms.items()}, gait_match=h(self.gait_match), energy=h(self.energy),
            aborts={k: h(v) for k, v in aborts.items()},
            foot_force=h(sens[:, L.foot_contact].reshape(n, 4, 4)[:, :, 1:]),
            foot_position=h(sens[:, L.foot_pos].reshape(n, 4, 3)), physics=self.physics_record(envs),
        )
