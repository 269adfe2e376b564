"""The physics backends: what advances the N ANYmal C worlds of a GaitEnv by one policy step.

Every backend has one contract, so the env's observations, rewards, aborts, resets, eq. 23 energy and
observers are one code path over any of them:

    rollout(state (N, nstate), control (N, dec, nu), state_out (N, dec, nstate), sensor_out (N, dec, nsensordata))

`state` rows are MuJoCo's mjSTATE_FULLPHYSICS vectors (robot.STATE_SPEC: time, qpos, qvel, ...), one
per world; physics step k holds control[:, k]; state_out[:, k] is the state after it and
sensor_out[:, k] the sensors MuJoCo evaluated at its start (mj_step's order).

- `mujoco` (the default): mujoco.rollout over one MjData per thread in MuJoCo's C++ thread pool,
  in float64.
- `warp`: MuJoCo Warp (the mujoco_warp package), all N worlds batched in one Data on a Warp device
  ("cpu", or "cuda:N" with the config's `device`), in float32. The env's arrays are torch tensors on
  that device (gait_sweep.sim.arrays); per policy step they are copied, float64 to float32 and back, into
  and out of MuJoCo Warp's own buffers through torch views of them (warp.to_torch), on the device:
  nothing crosses to the host. On a CUDA device the dec steps run as one captured CUDA
  graph. On Warp's CPU device it is a correctness path (kernels run one world after another), not a
  speed path.

Model limits of `warp`, refused by name at config time (gait_sweep.config.environment): MuJoCo Warp has
no PGS solver (env.solver.solver must be newton or cg). Anything else of a model it cannot run is refused
when the env is built, with MuJoCo Warp's own reason.
"""

from __future__ import annotations

from typing import Protocol

import mujoco
import mujoco.rollout
import numpy as np

from gait_sweep.config.checks import ConfigError
from gait_sweep.config.environment import BACKENDS
from gait_sweep.sim.arrays import Array
from gait_sweep.sim.robot import STATE_SPEC


class Physics(Protocol):
    name: str  # the backend, as the profiler and benchmark label its time

    def rollout(self, state: Array, control: Array, state_out: Array, sensor_out: Array) -> None:
        """The env's own kind of array (gait_sweep.sim.arrays): numpy for mujoco, torch for warp."""

    def sync_model(self) -> None:
        """The host MjModel's actuator parameters changed (a training schedule): use them from the
        next rollout on."""

    def discard(self, worlds: Array) -> None:
        """These worlds (a bool mask) diverged and go back to the stance: drop what the backend carries
        for them beyond the state rows."""

    def close(self) -> None: ...


class MujocoPhysics:
    """mujoco.rollout in MuJoCo's C++ thread pool, reading the host MjModel itself."""

    name = "mujoco.rollout"

    def __init__(self, model: mujoco.MjModel, num_envs: int, nthread: int) -> None:
        self.datas = [mujoco.MjData(model) for _ in range(nthread)]
        self.pool = mujoco.rollout.Rollout(nthread=nthread if nthread > 1 else 0)
        # skip_checks=True wants the model list and chunk size spelled out (rollout's own defaults)
        self._models = [model] * num_envs
        self._chunk = max(1, num_envs // (nthread * 10))

    def rollout(self, state, control, state_out, sensor_out) -> None:
        self.pool.rollout(self._models, self.datas, state, control, nstep=control.shape[1], state=state_out,
                          sensordata=sensor_out, skip_checks=True, chunk_size=self._chunk)

    def sync_model(self) -> None:
        pass  # the rollout reads the host model

    def discard(self, worlds: np.ndarray) -> None:
        pass  # C MuJoCo resets a diverged world's data itself

    def close(self) -> None:
        self.pool.close()


def warp_device(device: str) -> str:
    """The Warp device for the config's `device` (cpu | cuda | cuda:N)."""
    return "cuda:0" if device == "cuda" else device


class WarpPhysics:
    """MuJoCo Warp: N worlds in one mujoco_warp Data on a Warp device, float32."""

    name = "mujoco_warp"

    def __init__(self, model: mujoco.MjModel, num_envs: int, decimation: int, device: str) -> None:
        try:
            import mujoco_warp as mjw
            import warp as wp
        except ImportError as e:
            raise ConfigError(f"env.backend: warp needs the mujoco-warp package (pip install -e \".[warp]\"): {e}") from e
        self.mjw, self.wp = mjw, wp
        self.model = model
        self.device = wp.get_device(warp_device(device))
        self.sig = int(STATE_SPEC)
        nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        with wp.ScopedDevice(self.device):
            self._put_model()
            d0 = mujoco.MjData(model)
            mujoco.mj_forward(model, d0)
            # room per world: up to 4 contacts per contact pair (a cylinder on a plane) and per geom that
            # collides by contype/conaffinity, each with up to 2 (condim - 1) pyramid rows, and the limits
            colliding = int(np.sum((model.geom_contype != 0) | (model.geom_conaffinity != 0)))
            nconmax = 4 * max(1, model.npair + colliding)
            self.data = mjw.put_data(model, d0, nworld=num_envs, nconmax=nconmax,
                                     njmax=2 * (int(model.geom_condim.max()) - 1) * nconmax + model.njnt)
            self._state_in = wp.zeros((num_envs, nstate), dtype=float)
            self._ctrl = wp.zeros((decimation, num_envs, model.nu), dtype=float)
            self._states = wp.zeros((decimation, num_envs, nstate), dtype=float)
            self._sensors = wp.zeros((decimation, num_envs, model.nsensordata), dtype=float)
        # torch views of the same memory: the env's tensors are copied in and out on the device
        self._state_in_t, self._ctrl_t = wp.to_torch(self._state_in), wp.to_torch(self._ctrl)
        self._states_t, self._sensors_t = wp.to_torch(self._states), wp.to_torch(self._sensors)
        self._graph = None

    def _put_model(self) -> None:
        try:
            self.m = self.mjw.put_model(self.model)
        except NotImplementedError as e:
            raise ConfigError(f"env.backend: warp cannot run this model: {e}") from e
        # the solver's iteration caps are the config's (env.solver), reached as often as in C MuJoCo,
        # which does not print them; the warnings that stay on (contacts or constraint rows beyond the
        # buffers) mean a world lost a contact that C MuJoCo would keep
        limits = self.mjw.OverflowType.ITERATIONS | self.mjw.OverflowType.LS_ITERATIONS
        self.m.opt.warn_overflow = int(self.m.opt.warn_overflow) & ~int(limits)

    def _advance(self) -> None:
        """The dec physics steps from _state_in under _ctrl, into _states and _sensors (device only)."""
        mjw, wp, m, d = self.mjw, self.wp, self.m, self.data
        mjw.set_state(m, d, self._state_in, self.sig)
        for k in range(self._ctrl.shape[0]):
            wp.copy(d.ctrl, self._ctrl[k])
            mjw.step(m, d)
            mjw.get_state(m, d, self._states[k], self.sig)
            wp.copy(self._sensors[k], d.sensordata)

    def rollout(self, state, control, state_out, sensor_out) -> None:
        """state, control, state_out, sensor_out: torch tensors (float64) on this backend's device."""
        wp = self.wp
        with wp.ScopedDevice(self.device):
            # float64 -> float32 on the device, into the buffers the captured graph reads
            self._state_in_t.copy_(state)
            self._ctrl_t.copy_(control.transpose(0, 1))
            if self.device.is_cuda:
                # on torch's current stream, so the copies in and out are ordered with the steps
                with wp.ScopedStream(wp.stream_from_torch(state.device)):
                    if self._graph is None:
                        self._advance()  # loads every kernel module before the capture
                        with wp.ScopedCapture() as capture:
                            self._advance()
                        self._graph = capture.graph
                    wp.capture_launch(self._graph)
            else:
                self._advance()
            state_out.copy_(self._states_t.transpose(0, 1))
            sensor_out.copy_(self._sensors_t.transpose(0, 1))

    def discard(self, worlds) -> None:
        # the solver's warm start stays on the device between calls, outside the state rows: a world
        # that went non-finite would start its next solve from NaN and diverge again, so it starts
        # from zero, as a fresh MjData does
        self.wp.to_torch(self.data.qacc_warmstart)[worlds] = 0.0

    def sync_model(self) -> None:
        # a new device model: MuJoCo Warp derives launch-time flags from the actuator parameters
        # (put_model), so copying the changed arrays alone would not do
        with self.wp.ScopedDevice(self.device):
            self._put_model()
        self._graph = None

    def close(self) -> None:
        self._graph = None


def make_physics(backend: str, model: mujoco.MjModel, num_envs: int, decimation: int, nthread: int,
                 device: str) -> Physics:
    if backend == "mujoco":
        return MujocoPhysics(model, num_envs, nthread)
    if backend == "warp":
        return WarpPhysics(model, num_envs, decimation, device)
    raise ConfigError(f"env.backend: one of {', '.join(BACKENDS)}, got {backend!r}")
