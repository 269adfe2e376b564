"""Per-step data of chosen envs, from a GaitEnv into an McapLog (layout: gait_sweep.logs.mcap_log).

`StepLogger(env, log, env_ids)` hooks into the env: at every step (before terminated envs are reset)
it writes one gait_sweep.Step message, the base and link transforms and the scene's arrows of each
logged env, and at every reset of a logged env one gait_sweep.Episode message with the start pose and
the robot's shapes (gait_sweep.logs.scene). With `one_episode`, an env stops being logged when its first
episode ends (an evaluation: what follows an abort's reset is not part of it). Only the logged envs
are touched, so logging one env of a training batch costs one env's worth of Python per step.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from gait_sweep.logs.mcap_log import McapLog
from gait_sweep.logs.scene import arrow_entities, floor_entity, robot_entities, scene_update
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS
from gait_sweep.sim.records import StepRecord

NS = 1_000_000_000


def _stamp(ns: int) -> dict:
    """A log time in ns as a Foxglove timestamp."""
    return {"sec": ns // NS, "nsec": ns % NS}


def _quat_xyzw(q_wxyz: np.ndarray) -> dict:
    return {"x": float(q_wxyz[1]), "y": float(q_wxyz[2]), "z": float(q_wxyz[3]), "w": float(q_wxyz[0])}


class StepLogger:
    """Writes the listed envs' every step to `log`; `labels[i]` names env_ids[i] (e.g. its command)."""

    def __init__(self, env, log: McapLog, env_ids: list[int] | np.ndarray, labels: list[str] | None = None,
                 one_episode: bool = False):
        self.env, self.log = env, log
        self.ids = np.asarray(env_ids, dtype=int)
        self.labels = dict(zip(self.ids.tolist(), labels if labels is not None else [f"env{i}" for i in self.ids]))
        self.one_episode = one_episode
        self.episodes = dict.fromkeys(self.ids.tolist(), 0)  # episodes each logged env has begun
        self.global_step = 0  # log time: policy steps since logging began, so time never runs backwards
        self.seconds = 0.0  # wall time spent in this logger (the benchmark reports it)
        m = env.model
        self._data = mujoco.MjData(m)
        self._bodies = [(b, m.body(b).name) for b in range(1, m.nbody)]
        self.mass = float(np.sum(m.body_mass))
        self._physics_dt = float(m.opt.timestep)
        env.add_step_hook(self.on_step, envs=self.ids)  # its record holds these envs' rows only
        env.reset_hooks.append(self.on_reset)
        self.log.write("/floor", "foxglove.SceneUpdate", scene_update([floor_entity(_stamp(self._now_ns()))]), self._now_ns())
        self.on_reset(self.ids)  # the episode in progress starts now, as far as this log knows

    def _now_ns(self) -> int:
        return int(round(self.global_step * self.env.dt * NS))

    def on_reset(self, ids: np.ndarray) -> None:
        t0 = time.perf_counter()
        env = self.env
        if self.one_episode:  # an env whose logged episode just ended is done
            begun = np.array([self.episodes[i] > 0 for i in self.ids.tolist()], dtype=bool)
            self.ids = self.ids[~(np.isin(self.ids, ids) & begun)]
        for i in np.intersect1d(ids, self.ids).tolist():
            self.log.write(f"/env{i}/episode", "gait_sweep.Episode", {
                "env": i, "label": self.labels[i], "episode": self.episodes[i], "command": env.command[i].tolist(),
                "start_position": env.qpos[i, :3].tolist(), "start_joint_position": env.qpos[i, 7:].tolist(),
                "policy_dt": env.dt, "physics_dt": self._physics_dt, "mass": self.mass,
            }, self._now_ns())
            self.episodes[i] += 1
            self.log.write(f"/env{i}/robot", "foxglove.SceneUpdate",
                           scene_update(robot_entities(env.model, f"env{i}", _stamp(self._now_ns()))), self._now_ns())
        self.seconds += time.perf_counter() - t0

    def on_step(self, rec: StepRecord) -> None:
        t0 = time.perf_counter()
        self.global_step += 1
        now = self._now_ns()
        s, ids, dt = rec.signals, self.ids, self.env.dt
        sub_tau, sub_q, sub_contact = rec.physics.joint_torque, rec.physics.joint_position, rec.physics.foot_contact
        for i in ids:
            r = rec.row(i)  # env i's row of the record
            qpos, qvel = rec.qpos[r], rec.qvel[r]
            msg = {
                "time": float(rec.step[r] * dt), "step": int(rec.step[r]), "command": rec.command[r].tolist(),
                "base": {"position": qpos[:3].tolist(), "orientation": _quat_xyzw(qpos[3:7]),
                         "lin_vel": s.base_lin_vel[r].tolist(), "ang_vel": s.base_ang_vel[r].tolist()},
                "joints": {"position": qpos[7:].tolist(), "velocity": qvel[6:].tolist(),
                           "torque": s.joint_torque[r].tolist()},
                "substeps": {"joint_torque": sub_tau[r].tolist(), "joint_position": sub_q[r].tolist(),
                             "foot_contact": sub_contact[r].tolist()},
                "feet": {"contact": s.contact[r].tolist(), "force": rec.foot_force[r].tolist(),
                         "position": rec.foot_position[r].tolist()},
                "desired_contact": s.gait_desired[r].tolist(),
                "gait_match": bool(rec.gait_match[r]),
                "rewards": {name: float(v[r]) for name, v in rec.rewards.items()},
                "energy": dict(zip(ENERGY_DEFINITIONS, rec.energy[r].tolist())),
                "aborts": rec.abort_names(r),
            }
            self.log.write(f"/env{int(i)}/step", "gait_sweep.Step", msg, now)
            self._write_transforms(int(i), qpos, now)
            arrows = arrow_entities(f"env{int(i)}", _stamp(now), rec.foot_position[r],
                                    rec.foot_force[r], s.contact[r], rec.command[r], s.base_lin_vel[r])
            self.log.write(f"/env{int(i)}/arrows", "foxglove.SceneUpdate", scene_update(arrows), now)
        self.seconds += time.perf_counter() - t0

    def _write_transforms(self, i: int, qpos: np.ndarray, now: int) -> None:
        d = self._data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.env.model, d)
        stamp = _stamp(now)
        for b, name in self._bodies:
            p, q = d.xpos[b], d.xquat[b]
            self.log.write("/tf", "foxglove.FrameTransform", {
                "timestamp": stamp, "parent_frame_id": "world", "child_frame_id": f"env{i}/{name}",
                "translation": {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])},
                "rotation": _quat_xyzw(q),
            }, now)

    def detach(self) -> None:
        self.env.remove_step_hook(self.on_step)
        self.env.reset_hooks.remove(self.on_reset)
