"""Run an exported gait_sweep policy in plain MuJoCo: numpy, mujoco and onnxruntime, nothing else.

    python gait_sweep/policy/replay.py EXPORT_DIR/policy.json [--vx 1.0] [--duration 10] [--physics-timestep S]
                                [--gait NAME]

This file imports nothing of gait_sweep, torch or rsl-rl: copy it into deployment code as it is. It
reads the sidecar that `gait-sweep export RUN_DIR` wrote (policy.json) beside the policy
(policy.onnx) and the model (policy.xml), runs one episode from the standstill at a fixed command and
prints what the evaluation reports: forward speed, distance, Cost of Transport under three energy
definitions, gait match, and whether and why the final-evaluation aborts ended it.

Per policy step: the observation is built term by term in the sidecar's order (base-frame linear and
angular velocity, gravity in the base frame, joint positions less the stance, joint velocities, foot
contacts, the command, the last action, the heading's sin and cos, the gait-reference slot, and where
the sidecar has one the gait slot: 1 in the column of the gait run, among the term's `slots`); the action
is clipped, turned into actuator inputs as `action.meaning` says and held for `decimation` physics steps.
The gait reference follows the measured contact sets through the reference sequence (free mode: it
advances when the next set, or one of the `max_skip` after it, is measured; clocked: by the clock).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import onnxruntime as ort

GRAVITY = 9.81
REQUIRED = {"format": str, "onnx": str, "model_xml": str, "observation": dict, "action": dict, "policy_dt": float,
            "physics_timestep": float, "decimation": int, "joints": list, "legs": list, "start": dict, "gait": dict,
            "aborts": dict, "sensors": dict}
TERM_WIDTHS = {"base_lin_vel": 3, "base_ang_vel": 3, "projected_gravity": 3, "joint_pos": 12, "joint_vel": 12,
               "foot_contact": 4, "command": 3, "last_action": 12, "heading": 2}


class SidecarError(ValueError):
    """A policy.json a runner cannot trust; the message names the file and the field."""


def load_sidecar(path: Path) -> dict:
    """The sidecar, checked: every field a runner reads is there with its type, and the observation's
    terms add up to the width the ONNX graph takes."""
    path = Path(path)
    try:
        side = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SidecarError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(side, dict):
        raise SidecarError(f"{path}: expected a JSON object")
    for key, kind in REQUIRED.items():
        if key not in side:
            raise SidecarError(f"{path}: {key}: missing")
        ok = isinstance(side[key], (int, float)) if kind is float else isinstance(side[key], kind)
        if not ok or isinstance(side[key], bool):
            raise SidecarError(f"{path}: {key}: expected {kind.__name__}, got {type(side[key]).__name__}")
    obs = side["observation"]
    terms = obs.get("terms")
    if not isinstance(terms, list) or not terms:
        raise SidecarError(f"{path}: observation.terms: missing or empty")
    for i, t in enumerate(terms):
        name, width = t.get("name"), t.get("width")
        if name == "gait_slot":  # one column per gait the sidecar's slots name
            slots = t.get("slots")
            if not isinstance(slots, list) or not slots or not all(isinstance(g, str) for g in slots):
                raise SidecarError(f"{path}: observation.terms[{i}].slots: a list of gait names, got {slots!r}")
            if width != len(slots):
                raise SidecarError(f"{path}: observation.terms[{i}].width: one column per slot ({len(slots)}), "
                                   f"got {width!r}")
            continue
        want = TERM_WIDTHS.get(name, None if name == "gait_reference" else -1)
        if want == -1:
            raise SidecarError(f"{path}: observation.terms[{i}].name: unknown term {name!r}")
        if not isinstance(width, int) or (want is not None and width != want) or width < 1:
            raise SidecarError(f"{path}: observation.terms[{i}].width: {name} takes {want or '9 or 10'}, got {width!r}")
        if name == "gait_reference" and width not in (9, 10):
            raise SidecarError(f"{path}: observation.terms[{i}].width: gait_reference takes 9 or 10, got {width!r}")
    total = sum(t["width"] for t in terms)
    if obs.get("size") != total:
        raise SidecarError(f"{path}: observation.size: {obs.get('size')!r}, but its terms add up to {total}")
    act = side["action"]
    for key in ("size", "scale", "clip", "mode", "stance_joint_pos"):
        if key not in act:
            raise SidecarError(f"{path}: action.{key}: missing")
    if act["mode"] not in ("torque", "pd"):
        raise SidecarError(f"{path}: action.mode: torque or pd, got {act['mode']!r}")
    if act["mode"] == "torque" and ("feedforward" not in act or "torque_limit" not in act):
        raise SidecarError(f"{path}: action.feedforward / action.torque_limit: missing for torque mode")
    ratio = side["policy_dt"] / side["physics_timestep"]
    if abs(ratio - side["decimation"]) > 1e-6 * ratio:
        raise SidecarError(f"{path}: decimation: {side['decimation']} physics steps of {side['physics_timestep']} s "
                           f"do not make the policy step {side['policy_dt']} s")
    return side


@dataclass
class GaitReference:
    """Where the robot is in the reference sequence, and the observation's gait slot."""

    member: dict
    dt: float
    index: int = 0
    time_in_state: float = 0.0
    steps: int = 0
    table: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        legs = ["LF", "RF", "LH", "RH"]
        self.table = np.array([[leg in s for leg in legs] for s in self.member["sequence"]], dtype=bool)

    def phase(self) -> float:
        return (self.steps * self.dt / self.member["period_s"] + 1e-9) % 1.0

    def update(self, contact: np.ndarray) -> bool:
        """Advance on the measured contact set; whether it equals the desired one."""
        k = len(self.table)
        self.steps += 1
        if self.member["mode"] == "clocked":
            self.index = int(math.floor(self.phase() * k)) % k
        else:
            for j in range(1, 2 + int(self.member["max_skip"])):
                if np.array_equal(contact, self.table[(self.index + j) % k]):
                    self.index = (self.index + j) % k
                    self.time_in_state = 0.0
                    break
            else:
                self.time_in_state += self.dt
        return bool(np.array_equal(contact, self.table[self.index]))

    def observation(self) -> np.ndarray:
        k = len(self.table)
        now, nxt = self.table[self.index], self.table[(self.index + 1) % k]
        if self.member["mode"] == "clocked":
            angle = 2 * math.pi * self.phase()
            extra = [math.sin(angle), math.cos(angle)]
        else:
            extra = [min(self.time_in_state / self.member["max_state_s"], 1.0)]
        return np.concatenate([now, nxt, extra]).astype(float)


def _rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """World vector v in the frame of the unit quaternion q (w x y z)."""
    w, u = q[0], q[1:]
    t = 2.0 * np.cross(u, v)
    return v - w * t + np.cross(u, t)


def _yaw(q: np.ndarray) -> tuple[float, float, float]:
    w, x, y, z = q
    s, c = 2 * (w * z + x * y), 1 - 2 * (y * y + z * z)
    h = math.hypot(s, c)
    return s / h, c / h, math.atan2(s, c)


class Replay:
    """One exported policy in one MuJoCo world (module docstring)."""

    def __init__(self, sidecar_path: Path, physics_timestep: float | None = None, gait: str | None = None):
        self.path = Path(sidecar_path)
        self.side = side = load_sidecar(self.path)
        folder = self.path.parent
        self.model = mujoco.MjModel.from_xml_path(str(folder / side["model_xml"]))
        self.dt = side["policy_dt"]
        # the evaluation's step by default, where eval.json was measured (older sidecars: the training's)
        self.timestep = physics_timestep or side.get("eval_physics_timestep") or side["physics_timestep"]
        self.decimation = int(round(self.dt / self.timestep))
        if abs(self.decimation * self.timestep - self.dt) > 1e-9 or self.decimation < 1:
            raise SidecarError(f"--physics-timestep {self.timestep}: does not split the policy step {self.dt} s")
        self.model.opt.timestep = self.timestep
        self.session = ort.InferenceSession(str(folder / side["onnx"]), providers=["CPUExecutionProvider"])
        self.input_name = self.session.get_inputs()[0].name
        width = self.session.get_inputs()[0].shape[-1]
        if isinstance(width, int) and width != side["observation"]["size"]:
            raise SidecarError(f"{self.path}: observation.size: {side['observation']['size']}, but "
                               f"{side['onnx']} takes {width}")
        members = {m["name"]: m for m in side["gait"].get("members", []) if m.get("sequence")}
        if gait is not None and gait not in members:
            raise SidecarError(f"--gait {gait}: not among the sidecar's gait.members ({', '.join(members) or 'none'})")
        self.gait_member = members.get(gait) if gait else next(iter(members.values()), None)
        # the gait slot's one-hot is fixed for the runner's one gait
        name = self.gait_member["name"] if self.gait_member else None
        self.gait_slot = next((np.array([float(name == slot) for slot in t["slots"]])
                               for t in side["observation"]["terms"] if t["name"] == "gait_slot"), None)
        sensor = lambda name: slice(self.model.sensor_adr[self.model.sensor(name).id],  # noqa: E731
                                    self.model.sensor_adr[self.model.sensor(name).id] + self.model.sensor(name).dim[0])
        sens = side["sensors"]
        self.torque_cols = [sensor(n).start for n in sens["joint_torque"]]
        self.contact_cols = [sensor(n).start for n in sens["foot_contact"]]  # the "found" flag of each foot
        self.floor_col = sensor(sens["floor_contacts"]).start

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """The policy's raw output for observations (N, size)."""
        return self.session.run(None, {self.input_name: obs.astype(np.float32)})[0]

    def ctrl(self, action: np.ndarray) -> np.ndarray:
        act = self.side["action"]
        if act["mode"] == "torque":
            lim = act["torque_limit"]
            return np.clip(np.asarray(act["feedforward"]) + act["scale"] * action, -lim, lim)
        return np.asarray(act["stance_joint_pos"]) + act["scale"] * action

    def run(self, command: tuple[float, float, float], duration_s: float) -> dict:
        """One episode from the standstill at `command`; what the evaluation reports of it."""
        side, m = self.side, self.model
        d = mujoco.MjData(m)
        d.qpos[:] = side["start"]["qpos"]
        mujoco.mj_forward(m, d)
        stance = np.asarray(side["action"]["stance_joint_pos"])
        clip = side["action"]["clip"]
        ab = side["aborts"]
        ref = GaitReference(self.gait_member, self.dt) if self.gait_member else None
        has_ref = any(t["name"] == "gait_reference" for t in side["observation"]["terms"])
        contact, last_action = np.zeros(4, dtype=bool), np.zeros(12)
        energy = np.zeros(3)  # signed, positive, absolute
        start_xy = d.qpos[:2].copy()
        speed_sum = match_sum = 0.0
        steps = int(round(duration_s / self.dt))
        ran, reason = 0, ""
        for step in range(steps):
            obs = self._observation(d, contact, command, last_action, stance, ref, has_ref)
            action = np.clip(self.actions(obs[None])[0].astype(float), -clip, clip)
            d.ctrl[:] = self.ctrl(action)
            non_foot = False
            for _ in range(self.decimation):
                q0 = d.qpos[7:].copy()
                mujoco.mj_step(m, d)
                work = d.sensordata[self.torque_cols] * (d.qpos[7:] - q0)
                energy += [work.sum(), np.maximum(work, 0).sum(), np.abs(work).sum()]
                non_foot |= d.sensordata[self.floor_col] > np.sum(d.sensordata[self.contact_cols])
            contact = d.sensordata[self.contact_cols] > 0
            last_action = action
            matched = ref.update(contact) if ref is not None else False
            speed_sum += _rotate_inverse(d.qpos[3:7], d.qvel[:3])[0]
            match_sum += matched
            ran = step + 1
            reason = self._abort(d, non_foot, ab) if ran > ab.get("grace_steps", 0) else ""
            if reason:
                break
        distance = float(np.linalg.norm(d.qpos[:2] - start_xy))
        mass = float(np.sum(m.body_mass))
        defined = distance >= side.get("min_distance_m", 0.0)
        cot = {k: (float(e / (mass * GRAVITY * distance)) if defined else None)
               for k, e in zip(("signed", "positive", "absolute"), energy)}
        return {"command": list(command), "aborted": bool(reason), "abort_reason": reason, "time_s": ran * self.dt,
                "mean_forward_speed": speed_sum / max(ran, 1), "distance_m": distance,
                "energy_j": dict(zip(("signed", "positive", "absolute"), energy.tolist())), "cot": cot,
                "gait_match": match_sum / max(ran, 1) if ref is not None else None,
                "physics_timestep": self.timestep, "decimation": self.decimation}

    def _observation(self, d, contact, command, last_action, stance, ref, has_ref) -> np.ndarray:
        q = d.qpos[3:7]
        sin_yaw, cos_yaw, _ = _yaw(q)
        parts = {"base_lin_vel": _rotate_inverse(q, d.qvel[:3]), "base_ang_vel": d.qvel[3:6],
                 "projected_gravity": _rotate_inverse(q, np.array([0.0, 0.0, -1.0])),
                 "joint_pos": d.qpos[7:] - stance, "joint_vel": d.qvel[6:], "foot_contact": contact.astype(float),
                 "command": np.asarray(command, dtype=float), "last_action": last_action,
                 "heading": np.array([sin_yaw, cos_yaw])}
        if has_ref:
            width = next(t["width"] for t in self.side["observation"]["terms"] if t["name"] == "gait_reference")
            parts["gait_reference"] = ref.observation() if ref is not None else np.zeros(width)
        if self.gait_slot is not None:
            parts["gait_slot"] = self.gait_slot
        return np.concatenate([parts[t["name"]] for t in self.side["observation"]["terms"]]).astype(np.float32)

    @staticmethod
    def _abort(d, non_foot: bool, ab: dict) -> str:
        names = ab.get("names", [])
        hits = []
        if "wrong_contact" in names and non_foot:
            hits.append("wrong_contact")
        z, z0 = d.qpos[2], ab["base_height_init"]
        if "height" in names and not (z0 - ab["height_below"] < z < z0 + ab["height_above"]):
            hits.append("height")
        limit = ab.get("yaw_limit_deg")
        if limit is not None and abs(_yaw(d.qpos[3:7])[2]) >= math.radians(limit):
            hits.append(f"yaw_{limit:g}")
        return ",".join(hits)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sidecar", type=Path, help="policy.json written by gait_sweep.policy.export")
    ap.add_argument("--vx", type=float, default=1.0, help="forward command, m/s")
    ap.add_argument("--vy", type=float, default=0.0)
    ap.add_argument("--yaw-rate", type=float, default=0.0)
    ap.add_argument("--duration", type=float, default=10.0, help="s")
    ap.add_argument("--physics-timestep", type=float, default=None,
                    help="s (default: the sidecar's eval_physics_timestep, where its eval.json was measured)")
    ap.add_argument("--gait", default=None, help="a gait set's member (default: its first)")
    args = ap.parse_args(argv)
    try:
        result = Replay(args.sidecar, args.physics_timestep, args.gait).run((args.vx, args.vy, args.yaw_rate),
                                                                           args.duration)
    except (SidecarError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
