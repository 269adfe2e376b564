"""The policy observation ("policy", float32): a table of terms, each a name, a width and a function.

OBS_TERMS below is the one home of the observation's layout: the env concatenates the terms in this
order (GaitEnv._compute_obs), `layout(cfg)` gives each term's slice for a config (tests, the policy's
input check, the memory estimate use it) and the lines below are generated from the table. A term's
function takes the env after its step (its public state: qpos, qvel, contact, command, actions and the
heading and gait-reference slots) and returns (N, width) values. Widths that depend on the config are
functions of it.

Every episode starts at the origin heading along +x, so the base's world yaw is the yaw relative to
the start, which the heading term carries.

Layout:
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from gait_sweep.config import JOINTS, LEGS, Config
from gait_sweep.mdp.geometry import quat_rotate_inverse
from gait_sweep.sim.arrays import namespace
from gait_sweep.sim.gaits import reference_width

N_JOINTS = len(LEGS) * len(JOINTS)  # 12: every leg's HAA, HFE, KFE


def _projected_gravity(e) -> Any:
    """Gravity's direction (0, 0, -1 in the world) in the base frame."""
    q = e.qpos[:, 3:7]
    down = namespace(q).zeros_like(q[:, 1:])
    down[:, 2] = -1.0
    return quat_rotate_inverse(q, down)


@dataclass(frozen=True)
class ObsTerm:
    name: str
    width: int | Callable[[Config], int]  # values per env, or a function of the run's config
    fn: Callable[[Any], Any]  # the env -> (N, width), in the env's kind of array (gait_sweep.sim.arrays)
    doc: str  # what it is and what measures it on the robot

    def size(self, cfg: Config) -> int:
        return self.width(cfg) if callable(self.width) else self.width


def _heading_width(cfg: Config) -> int:
    """2 with env.observe_heading (the default), else 0"""
    return 2 if cfg.env.observe_heading else 0


def _slot_width(cfg: Config) -> int:
    """len(env.gait_slots): one column a named gait, 0 by default"""
    return len(cfg.env.gait_slots)


def _gait_width(cfg: Config) -> int:
    """9 (free) or 10 (clocked) with a gait or a gait set, 0 with gait=none"""
    return reference_width(cfg.gait)


OBS_TERMS: tuple[ObsTerm, ...] = (
    ObsTerm("base_lin_vel", 3, lambda e: quat_rotate_inverse(e.qpos[:, 3:7], e.qvel[:, :3]),
            "base linear velocity, base frame (state estimator)"),
    ObsTerm("base_ang_vel", 3, lambda e: e.qvel[:, 3:6],
            "base angular velocity, base frame (IMU gyro; MuJoCo's free joint gives it in the body frame)"),
    ObsTerm("projected_gravity", 3, _projected_gravity, "gravity's direction, base frame (IMU orientation)"),
    ObsTerm("joint_pos", N_JOINTS, lambda e: e.qpos[:, 7:] - e.stance_joints,
            "joint positions - stance, LF RF LH RH x HAA HFE KFE (encoders)"),
    ObsTerm("joint_vel", N_JOINTS, lambda e: e.qvel[:, 6:], "joint velocities (encoders)"),
    ObsTerm("foot_contact", len(LEGS), lambda e: e.contact, "foot contacts, 0/1 (foot contact sensing)"),
    ObsTerm("command", 3, lambda e: e.command, "command vx, vy, yaw rate"),
    ObsTerm("last_action", N_JOINTS, lambda e: e.actions, "the previous action (clipped)"),
    ObsTerm("heading", _heading_width, lambda e: e.heading(),
            "sin, cos of the base yaw relative to the episode's start (env.observe_heading)"),
    ObsTerm("gait_reference", _gait_width, lambda e: e.gait_reference(),
            "GaitTracker.observation(): the desired and the next contact set (4 + 4, 0/1), then the time in "
            "state (free, 1) or the stride phase's sin, cos (clocked, 2)"),
    ObsTerm("gait_slot", _slot_width, lambda e: e.gait_slot(),
            "1 in the column of the gait the env runs among env.gait_slots, else 0 (the sidecar's term lists "
            "the slots)"),
)


def layout(cfg: Config) -> dict[str, slice]:
    """Each term's columns in the observation of a run with this config (zero-width terms included)."""
    out, at = {}, 0
    for t in OBS_TERMS:
        n = t.size(cfg)
        out[t.name] = slice(at, at + n)
        at += n
    return out


def size(cfg: Config) -> int:
    """The observation's width for this config."""
    return sum(t.size(cfg) for t in OBS_TERMS)


def describe() -> str:
    """The layout as text, one line per term (this module's docstring ends with it)."""
    lines = []
    for t in OBS_TERMS:
        width = t.width.__doc__ if callable(t.width) else str(t.width)
        lines.append(f"  {t.name:<18} {width}: {t.doc}")
    return "\n".join(lines)


__doc__ += describe() + "\n"
