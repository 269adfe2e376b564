"""The vectorised ANYmal C environment: rsl_rl's VecEnv over N MuJoCo worlds.

All per-env state lives in (N, ...) arrays of one kind (gait_sweep.sim.arrays): numpy on the host with the
mujoco backend (mujoco.rollout's C++ thread pool reads and writes them in place), torch tensors on the
env's device with env.backend=warp (MuJoCo Warp's batched worlds copy to and from them there). One call of
the physics backend advances every env by `decimation` physics steps; rewards, aborts, resets and
observations are array operations over all envs (no Python loop over envs), the same code for both
kinds. On a device the host still reads, per step, whether a world diverged and which envs ended
(their resets draw on the host's random streams, so both kinds draw the same numbers); the logged
means stay on the device.

Observers (gait_sweep.sim.observers) see host numpy arrays; the training metrics are
gait_sweep.sim.training_log's.

The observation is the table of terms in gait_sweep.sim.observations (OBS_TERMS: name, width, function):
base velocities, projected gravity, joint states, foot contacts, the command, the last action, the
heading and the gait-reference slot; its width for a config is observations.size(cfg).

Timing note: MuJoCo evaluates sensors at the start of each physics step, so the sensor row of the
last sub-step describes the state 1 physics step before the returned state. Observations are
therefore computed from the returned state itself; contacts, foot kinematics and torques come from
the sensors (the torque is the one applied during the last sub-step).
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from gait_sweep.config import Config
from gait_sweep.mdp.constraints import AbortState, evaluate_aborts
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, actuator_energies
from gait_sweep.mdp.geometry import quat_rotate_inverse, quat_to_rpy, yaw_sin_cos
from gait_sweep.mdp.rewards import RewardTable, Signals, lin_vel_best
from gait_sweep.run.resources import cpu_share
from gait_sweep.sim import observations
from gait_sweep.sim.actuation import Actuation
from gait_sweep.sim.arrays import Array, Arrays
from gait_sweep.sim.commands import CommandSampler
from gait_sweep.sim.gaits import GaitTracker
from gait_sweep.sim.observations import N_JOINTS
from gait_sweep.sim.observers import StepObservers
from gait_sweep.sim.physics import make_physics
from gait_sweep.sim.robot import STATE_SPEC, SensorLayout, build_model, stance_qpos
from gait_sweep.sim.training_log import TrainingLog

MAX_SPEED = 1e3  # rad/s or m/s in any generalised velocity: beyond it a world has diverged
MEMBER_GROUP = "gait_member"  # the observation group of each env's gait member (GaitEnv(member_obs=True))


def env_device(cfg: Config) -> str:
    """Where a GaitEnv of this config keeps its arrays: the host for the mujoco backend, the config's
    device for the others (the physics runs there)."""
    return "cpu" if cfg.env.backend == "mujoco" else cfg.device


class _Events(NamedTuple):
    """What _advance_trackers found this step, for the pure reads after it."""

    touchdown: Array  # (N, 4) feet that touched down this step
    swing_time: Array  # (N, 4) the ended swing's air time at a touchdown, else 0
    prev_torque: Array  # (N, 12) last step's joint torques
    gait_live: Array  # (N,) the gait tracker pays r_gg this step


class GaitEnv(StepObservers, TrainingLog, VecEnv):
    """rsl_rl VecEnv for ANYmal C on flat ground; see the module docstring for the observation."""

    def __init__(self, cfg: Config, num_envs: int, device: str = "cpu", seed: int = 0, member_obs: bool = False):
        self.cfg = cfg
        # a second observation group, "gait_member" (N, 1): each env's gait (index into the gait's members),
        # for the teachers of a distillation; the policy never reads it
        self.member_obs = member_obs
        self.num_envs = num_envs
        self.num_actions = N_JOINTS
        self.device = device
        self.dt = cfg.env.dt
        self.max_episode_length = int(round(cfg.env.episode_length_s / self.dt))
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long, device=device)
        self.rng = np.random.default_rng(seed)

        self.rewards = RewardTable(cfg.reward, self.dt)
        self.commands = CommandSampler(cfg.env.command, window_steps=self.max_episode_length)
        # the lin_vel sum of a full episode of perfect tracking: the curriculum's yardstick
        self.lin_vel_episode_best = lin_vel_best(cfg.reward, self.dt) * self.max_episode_length
        self.model = build_model(cfg.robot, cfg.control, cfg.env)
        self.layout = SensorLayout.of(self.model)
        self.nthread = cfg.env.nthread or cpu_share()  # 0: this process's CPUs (gait_sweep.run.resources)
        # the kind of every per-env array: numpy for mujoco.rollout, torch on the device for the others
        self.arrays = a = Arrays.host() if cfg.env.backend == "mujoco" else Arrays.torch_on(device)
        self.physics = make_physics(cfg.env.backend, self.model, num_envs, cfg.env.decimation, self.nthread,
                                    str(a.device))
        self._init_state_template()

        self.stance_joints = a.asarray(stance_qpos(cfg.robot)[7:])
        self.base_height_init = cfg.robot.standing_pose.base_height
        self.foot_radius = cfg.robot.foot.radius
        # actions -> torques, and the training-time schedules (which the backend must then see)
        self.actuation = Actuation(self.model, cfg, on_change=self.physics.sync_model, arrays=a)
        # a gait set's per-episode draw has its own stream, so single-gait runs keep theirs unchanged
        self.gait = GaitTracker(cfg.gait, num_envs, self.dt, rng=np.random.default_rng([seed, 1]), arrays=a)
        # member -> its one-hot among env.gait_slots (zeros for a gait without a slot)
        slots = [[name == slot for slot in cfg.env.gait_slots] for name in self.gait.names]
        self._slot_table = a.asarray(np.array(slots, dtype=np.float32).reshape(len(slots), -1))
        columns = observations.layout(cfg)
        self._obs_columns = [(t, columns[t.name]) for t in observations.OBS_TERMS if t.size(cfg)]
        self.obs_size = observations.size(cfg)
        # its own random stream for within-episode command changes, so runs without them keep their numbers
        self._command_rng = np.random.default_rng([seed, 2])
        self._init_buffers(num_envs)
        self.fixed_command: Array | None = None  # (N, 3): evaluation pins each env's command
        # per env, a factor on the reset noise: evaluation starts some envs from the exact stance (0);
        # the draws are made whatever the factor, so the other envs' starts do not change
        self.start_noise = np.ones(num_envs)
        self._init_observers()
        self.blowups_total = 0
        self._reset_envs(a.xp.arange(num_envs, device=a.device))
        self._obs = self._compute_obs()

    # ------------------------------------------------------------------------------------ state
    def _init_buffers(self, n: int) -> None:
        """The per-env arrays, zero: the physics rollout's in- and outputs and the step's state."""
        a, xp, m, dec = self.arrays, self.arrays.xp, self.model, self.cfg.env.decimation
        nstate = mujoco.mj_stateSize(m, STATE_SPEC)
        self._template = a.asarray(self.template)
        self.state = a.asarray(np.tile(self.template, (n, 1)))
        self._state_out = a.zeros((n, dec, nstate))
        self._sensor_out = a.zeros((n, dec, m.nsensordata))
        self._control = a.zeros((n, dec, m.nu))
        self._dq = a.zeros((n, dec, N_JOINTS))  # joint displacement per physics sub-step (eq. 23)
        self.sensors = a.zeros((n, m.nsensordata))
        self.command = a.zeros((n, 3))
        # policy steps until each env redraws its command within the episode (env.command.resample_s)
        self.command_countdown = a.zeros(n, dtype=xp.int64)
        self.actions = a.zeros((n, N_JOINTS))
        self.joint_torque = a.zeros((n, N_JOINTS))
        self.prev_joint_vel, self.prev_base_vz = a.zeros((n, N_JOINTS)), a.zeros(n)
        self.contact = a.zeros((n, 4), dtype=xp.bool)
        self.air_time = a.zeros((n, 4))
        self.episode_sums = {name: a.zeros(n) for name in self.rewards.names}
        # eq. 23 since the episode began, accumulated at physics rate; columns ENERGY_DEFINITIONS
        self.energy = a.zeros((n, len(ENERGY_DEFINITIONS)))
        self.gait_match = a.zeros(n, dtype=xp.bool)
        self.blown = a.zeros(n, dtype=xp.bool)  # worlds that diverged in the last step

    def _init_state_template(self) -> None:
        m = self.model
        d = mujoco.MjData(m)
        d.qpos[:] = stance_qpos(self.cfg.robot)
        mujoco.mj_forward(m, d)
        self.template = np.zeros(mujoco.mj_stateSize(m, STATE_SPEC))
        mujoco.mj_getState(m, d, self.template, STATE_SPEC)
        qpos_at = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_TIME)
        self.qpos_slice = slice(qpos_at, qpos_at + m.nq)
        self.qvel_slice = slice(qpos_at + m.nq, qpos_at + m.nq + m.nv)
        self.joint_qpos_slice = slice(qpos_at + 7, qpos_at + m.nq)

    @property
    def qpos(self) -> Array:
        return self.state[:, self.qpos_slice]

    @property
    def qvel(self) -> Array:
        return self.state[:, self.qvel_slice]

    def _reset_envs(self, ids: Array) -> None:
        """New episodes for the envs `ids` (indices in the env's kind of array). The random draws come
        from the host's streams whatever the kind, so both kinds of env start the same episodes."""
        k = len(ids)
        if k == 0:
            return
        a, e = self.arrays, self.cfg.env
        state = np.tile(self.template, (k, 1))
        qpos = state[:, self.qpos_slice]
        qvel = state[:, self.qvel_slice]
        scale = self.start_noise[a.to_numpy(ids)][:, None]
        qpos[:, 7:] += scale * self.rng.uniform(-e.init_joint_noise, e.init_joint_noise, (k, N_JOINTS))
        qvel[:, :6] = scale * self.rng.uniform(-e.init_velocity_noise, e.init_velocity_noise, (k, 6))
        self.state[ids] = a.asarray(state)
        if self.fixed_command is not None:
            self.command[ids] = self.fixed_command[ids]
        else:
            self.command[ids] = a.asarray(self.commands.sample(self.rng, k))
            if self.commands.resamples:
                self.command_countdown[ids] = a.asarray(self.commands.interval_steps(self._command_rng, k, self.dt))
        for buf in (self.actions, self.joint_torque, self.prev_joint_vel, self.air_time, self.energy):
            buf[ids] = 0.0
        self.prev_base_vz[ids] = 0.0
        self.gait.reset(ids)
        self.contact[ids] = False  # the stance keyframe holds the feet 1 mm above the floor
        self.episode_length_buf[torch.as_tensor(ids, device=self.device)] = 0
        for s in self.episode_sums.values():
            s[ids] = 0.0
        if self.reset_hooks:
            host_ids = a.to_numpy(ids)
            for hook in self.reset_hooks:
                hook(host_ids)

    def set_commands(self, command: np.ndarray) -> None:
        """Pin each env's command (vx, vy, yaw rate), now and across resets (evaluation)."""
        pinned = np.broadcast_to(np.asarray(command, dtype=float), tuple(self.command.shape))
        self.fixed_command = self.arrays.asarray(pinned)
        self.command[:] = self.fixed_command
        self._obs = self._compute_obs()

    def set_gaits(self, member) -> None:
        """Switch each env to gait `member` (N,) now and across resets, its tracker restarted at the new
        gait's first state (evaluation: a gait change within an episode)."""
        self.gait.pin(member)
        self.gait.reset(self.arrays.xp.arange(self.num_envs, device=self.arrays.device))
        self._obs = self._compute_obs()

    # ---------------------------------------------------------------------------------- stepping
    def physics_step(self, ctrl: Array) -> None:
        """Advance every env by `decimation` physics steps under constant ctrl (N, nu)."""
        xp = self.arrays.xp
        self._control[:] = ctrl[:, None, :]
        t_expected = self.state[:, 0] + self._control.shape[1] * self.model.opt.timestep
        self.physics.rollout(self.state, self._control, self._state_out, self._sensor_out)
        # A diverged world must not poison rewards, energy or the PPO batch. MuJoCo resets a world whose
        # accelerations blow up (printing a warning): its clock (state[0]) jumps back. NaN/inf that got
        # through and velocities no robot reaches count too. Such a world goes back to the stance with
        # zero sensors, and step() ends its episode.
        final = self._state_out[:, -1]
        blown = xp.abs(final[:, 0] - t_expected) > 0.5 * self.model.opt.timestep
        # NaN/inf propagate through the sums
        blown |= ~xp.isfinite(xp.sum(final, axis=1) + xp.sum(self._sensor_out[:, -1], axis=1))
        blown |= xp.max(xp.abs(final[:, self.qvel_slice]), axis=1) > MAX_SPEED
        self.blown = blown
        if xp.any(blown):
            self.blowups_total += int(xp.sum(xp.astype(blown, xp.int64)))
            self._state_out[blown] = self._template
            self._sensor_out[blown] = 0.0
            self.state[blown] = self._template
            self.physics.discard(blown)
        # eq. 23 per sub-step: sensor row k holds the torque applied from state k-1 to state k
        q = self._state_out[:, :, self.joint_qpos_slice]
        dq = self._dq
        dq[:, 0] = q[:, 0] - self.state[:, self.joint_qpos_slice]
        dq[:, 1:] = q[:, 1:] - q[:, :-1]
        self.energy += xp.sum(actuator_energies(self._sensor_out[:, :, self.layout.joint_torque], dq), axis=1)
        self.state[:] = self._state_out[:, -1]
        self.sensors = self._sensor_out[:, -1]

    def _episode_steps(self) -> Array:
        """(N,) policy steps since each episode began, in the env's kind of array."""
        buf = self.episode_length_buf
        return buf if self.arrays.is_torch else buf.cpu().numpy()

    def _episode_time(self, steps: Array) -> Array:
        """Episode steps in s, float64 (torch would take int64 x float to float32)."""
        xp = self.arrays.xp
        return xp.astype(steps, xp.float64) * self.dt

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        if self.before_step is not None:
            self.before_step()
        ar, xp = self.arrays, self.arrays.xp
        if ar.is_torch:
            act = actions.detach().to(ar.device, torch.float64)
        else:
            act = actions.detach().to("cpu", torch.float64).numpy()
        act = xp.clip(act, -self.cfg.control.action_clip, self.cfg.control.action_clip)
        self.actions[:] = act
        # the reference's swing legs, from the phase the tracker reached with the last step
        swing = ~self.gait.reference() & self.gait.has_reference()[:, None] if self.actuation.follows_gait else None
        self.physics_step(self.actuation.ctrl(act, swing))
        self.episode_length_buf += 1

        events = self._advance_trackers()
        roll, pitch, yaw = quat_to_rpy(self.qpos[:, 3:7])
        signals = self._signals(events, roll, pitch)
        reward, terms = self.rewards.compute(signals)
        for name, value in terms.items():
            self.episode_sums[name] += value
        ep_len = self._episode_steps()
        armed = ep_len > self.cfg.constraints.grace_steps
        hits = evaluate_aborts(self.cfg.constraints, self._abort_state(signals, yaw))
        aborts = {name: hit & armed for name, hit in hits.items()}
        aborts["physics_blowup"] = ar.copy(self.blown)  # always on, armed or not
        reward = xp.where(self.blown, 0.0, reward)  # no branch: on a device, no wait
        terminated = ar.zeros(self.num_envs, dtype=xp.bool)
        for hit in aborts.values():
            terminated |= hit
        time_out = ep_len >= self.max_episode_length
        done = terminated | time_out
        if self.cfg.env.command.curriculum.enabled and self.fixed_command is None:
            # an env with no reference gait (gait=none) is judged on its tracking alone
            match = xp.where(self.gait.has_reference(), self.gait.episode_match(), 1.0)
            self.commands.record(ar.to_numpy(self.episode_sums["lin_vel"][done] / self.lin_vel_episode_best),
                                 ar.to_numpy(match[done]))

        extras = {"time_outs": torch.as_tensor(time_out & ~terminated, device=self.device),
                  "log": self._log(done, aborts, signals)}
        self.prev_joint_vel[:] = signals.joint_vel
        self.prev_base_vz[:] = signals.base_vz
        self._record_parts, self._last_record = (ep_len, signals, terms, aborts), None
        if self._step_hooks:
            # on the host a record of every env is views (free); on a device, rows cost copies
            rows = self._observed_envs() if self.arrays.is_torch else None
            record = self.last_record if rows is None else self._record(*self._record_parts, envs=rows)
            for hook, _ in self._step_hooks:
                hook(record)
        self._redraw_commands(~done)
        self._reset_envs(xp.nonzero(done)[0])
        self._obs = self._compute_obs()
        return (self._obs, ar.to_torch(xp.astype(reward, xp.float32), self.device),
                torch.as_tensor(done, dtype=torch.long, device=self.device), extras)

    def _redraw_commands(self, running: Array) -> None:
        """Within-episode command changes: the running envs whose countdown ran out draw a new command
        and a new countdown. Pinned (evaluation) commands never change."""
        if not self.commands.resamples or self.fixed_command is not None:
            return
        a = self.arrays
        self.command_countdown -= 1
        ids = a.xp.nonzero(running & (self.command_countdown <= 0))[0]
        k = len(ids)
        if k:
            self.command[ids] = a.asarray(self.commands.sample(self._command_rng, k))
            self.command_countdown[ids] = a.asarray(self.commands.interval_steps(self._command_rng, k, self.dt))

    def _advance_trackers(self) -> "_Events":
        """Advance what the step changes besides the physics: foot contacts and air times, the torque
        history and the gait tracker. Everything after this reads state without changing it."""
        L, sens, n, a = self.layout, self.sensors, self.num_envs, self.arrays
        contact = sens[:, L.foot_contact].reshape(n, 4, 4)[:, :, 0] > 0
        touchdown = contact & ~self.contact
        self.air_time += self.dt
        swing_time = a.xp.where(touchdown, self.air_time, 0.0)
        self.air_time[contact] = 0.0
        self.contact = contact
        prev_torque = a.copy(self.joint_torque)
        self.joint_torque = a.copy(sens[:, L.joint_torque])
        self.gait_match, gait_live = self.gait.update(contact)
        return _Events(touchdown, swing_time, prev_torque, gait_live)

    def _signals(self, ev: "_Events", roll: Array, pitch: Array) -> Signals:
        """The reward inputs of this step (a pure read of the state after _advance_trackers)."""
        L, sens, n, a = self.layout, self.sensors, self.num_envs, self.arrays
        quat = self.qpos[:, 3:7]
        lin_vel_w = self.qvel[:, :3]
        foot_pos = sens[:, L.foot_pos].reshape(n, 4, 3)
        cmd, zero = self.command, a.zeros(n)
        return Signals(
            dt=self.dt,
            base_lin_vel=quat_rotate_inverse(quat, lin_vel_w),
            lin_vel_cmd=a.xp.stack([cmd[:, 0], cmd[:, 1], zero], axis=1),
            base_ang_vel=self.qvel[:, 3:6],  # MuJoCo's free-joint angular velocity is in the body frame
            ang_vel_cmd=a.xp.stack([zero, zero, cmd[:, 2]], axis=1),
            joint_torque=self.joint_torque,
            prev_joint_torque=ev.prev_torque,
            joint_vel=self.qvel[:, 6:],
            prev_joint_vel=self.prev_joint_vel,
            foot_height=foot_pos[:, :, 2] - self.foot_radius,
            foot_vel=sens[:, L.foot_vel].reshape(n, 4, 3),
            contact=self.contact,
            touchdown=ev.touchdown,
            air_time=ev.swing_time,
            roll=roll,
            pitch=pitch,
            base_height=a.copy(self.qpos[:, 2]),
            base_height_target=self.base_height_init,
            base_vz=a.copy(lin_vel_w[:, 2]),
            prev_base_vz=self.prev_base_vz,
            gait_desired=self.gait.desired() if self.gait.enabled else a.zeros((n, 4), dtype=a.xp.bool),
            gait_next=self.gait.next_desired() if self.gait.enabled else a.zeros((n, 4), dtype=a.xp.bool),
            gait_live=ev.gait_live,
            gait_set=self.gait.has_reference(),
            gait_state_time=a.copy(self.gait.time_in_state) if self.gait.enabled else zero,
        )

    def _abort_state(self, s: Signals, yaw: Array) -> AbortState:
        L, n, sub, xp = self.layout, self.num_envs, self._sensor_out, self.arrays.xp
        # any sub-step in which the floor touched more than the feet
        foot_found = xp.sum(sub[:, :, L.foot_contact].reshape(n, sub.shape[1], 4, 4)[..., 0], axis=2)
        non_foot = xp.any(sub[:, :, L.floor_contacts.start] > foot_found, axis=1)
        return AbortState(non_foot_contact=non_foot, base_height=s.base_height,
                          base_height_init=self.base_height_init, base_xy=self.arrays.copy(self.qpos[:, :2]), yaw=yaw)

    # ------------------------------------------------------------------------------ observations
    def learning_state(self) -> dict:
        """What training has changed in the env itself, kept in every checkpoint (gait_sweep.run.train) so
        that a resumed run goes on from it: the speed curriculum's top and the adaptive draw's running
        gait match per member (NaN: not seen yet)."""
        return {"curriculum_vx_max": float(self.commands.vx_max),
                "gait_running_match": [float(m) for m in self.gait.running_match]}

    def restore_learning_state(self, state: dict) -> None:
        self.commands.vx_max = float(state["curriculum_vx_max"])
        self.gait.running_match[:] = state["gait_running_match"]

    def gait_reference(self) -> Array:
        """The observation's gait-reference slot (N, gait.observation_dim); empty with gait=none."""
        return self.gait.observation()

    def gait_slot(self) -> Array:
        """The observation's gait slot (N, len(env.gait_slots)): each env's gait, one-hot."""
        return self._slot_table[self.gait.member]

    def heading(self) -> Array:
        """The observation's heading slot (N, 2): sin, cos of the yaw since the start; (N, 0) when off.
        Every episode starts heading along +x, so the world yaw is the yaw relative to the start."""
        if not self.cfg.env.observe_heading:
            return self.arrays.zeros((self.num_envs, 0))
        return yaw_sin_cos(self.qpos[:, 3:7])

    def _compute_obs(self) -> TensorDict:
        # each term is cast straight into a fresh float32 block (a new array each step: the policy and
        # rsl-rl's storage may still hold the last one)
        a = self.arrays
        obs = a.xp.empty((self.num_envs, self.obs_size), dtype=a.xp.float32, device=a.device)
        for term, cols in self._obs_columns:
            obs[:, cols] = term.fn(self)
        groups = {"policy": a.to_torch(obs, self.device)}
        if self.member_obs:
            groups[MEMBER_GROUP] = a.to_torch(self.gait.member[:, None], self.device).to(torch.float32)
        return TensorDict(groups, batch_size=[self.num_envs], device=self.device)

    def get_observations(self) -> TensorDict:
        return self._obs

    def reset(self) -> TensorDict:
        self._reset_envs(self.arrays.xp.arange(self.num_envs, device=self.arrays.device))
        self._obs = self._compute_obs()
        return self._obs

    def close(self) -> None:
        self.physics.close()

    @property
    def obs_dim(self) -> int:
        return self.obs_size
