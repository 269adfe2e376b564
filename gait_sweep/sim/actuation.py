"""How the policy's 12 outputs become joint torques (control group), and the training-time schedules
that act on the model's actuators: the fading PD prior's weight and the torque-limit curriculum.

The actuators are built by gait_sweep.sim.robot: in PD mode MuJoCo evaluates kp (target - q) - kd qdot at
every physics step; in torque mode ctrl is the torque itself, held over the policy step, and with a
PD prior the actuator's affine bias adds beta [kp (q_ref - q) - kd qdot] at every physics step, q_ref the
stance or, with control.prior.swing_flexion, the gait's reference motion (its swing legs flexed).
A fresh model (an evaluation env) has beta = 0 and the full peak torque: pure torque.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from gait_sweep.config import Config
from gait_sweep.sim.arrays import Array, Arrays, namespace
from gait_sweep.sim.robot import stance_qpos, stance_torques


class Actuation:
    def __init__(self, model: mujoco.MjModel, cfg: Config, on_change: Callable[[], None] = lambda: None,
                 arrays: Arrays | None = None) -> None:
        self.model = model
        self.on_change = on_change  # called after a schedule changed the model's actuators
        self.control = cfg.control
        self.stance_joints = stance_qpos(cfg.robot)[7:]
        self.peak_torque = cfg.robot.actuators.peak_torque
        self.torque_limit = self.peak_torque  # lowered only by a training curriculum (control.torque_limit)
        is_torque = cfg.control.mode == "torque"
        # torque mode with feedforward=stance: the torques that hold the standing pose, added to the output
        self.torque_feedforward = (stance_torques(cfg.robot, cfg.env)
                                   if is_torque and cfg.control.feedforward == "stance" else np.zeros(12))
        self.prior = cfg.control.prior
        self.prior_weight = 0.0  # beta of the fading PD prior; 0: pure torque
        # the per-joint constants in the kind of array the actions come in (the env's)
        arrays = arrays or Arrays.host()
        self._stance = arrays.asarray(self.stance_joints)
        self._feedforward = arrays.asarray(self.torque_feedforward)
        self._swing_offset = arrays.asarray(swing_offset(self.stance_joints, self.prior.swing_flexion))
        self._leg_of_joint = arrays.asarray(np.repeat(np.arange(4), 3))

    @property
    def follows_gait(self) -> bool:
        """The prior is on now and its reference is the gait's motion: ctrl wants the swing legs."""
        return bool(self.prior_weight) and self.prior.swing_flexion > 0.0

    def set_prior_weight(self, beta: float) -> None:
        """Weight of the fading PD prior (torque mode with control.prior): MuJoCo then adds
        beta [kp (q_stance - q) - kd qdot] to the policy's torque at every physics step. 0 (the value a
        model starts with, hence in evaluation) leaves the policy's torque alone, constant over the
        policy step."""
        if not self.prior.enabled:
            raise ValueError("set_prior_weight: control.prior is off (kp = kd = 0) or the mode is not torque")
        self.prior_weight = float(beta)
        self.model.actuator_biasprm[:, 1] = -self.prior_weight * self.prior.kp
        self.model.actuator_biasprm[:, 2] = -self.prior_weight * self.prior.kd
        self.on_change()

    def set_torque_limit_fraction(self, fraction: float) -> None:
        """Clip every actuator at fraction x the peak torque (the limit curriculum, torque mode): the
        policy's torque and, with the prior, its sum with the PD part both stop there."""
        if self.control.mode != "torque" or not 0.0 < fraction <= 1.0:
            raise ValueError(f"set_torque_limit_fraction: torque mode and a fraction in (0, 1], got {fraction} "
                             f"in mode {self.control.mode!r}")
        self.torque_limit = fraction * self.peak_torque
        self.model.actuator_forcerange[:] = [-self.torque_limit, self.torque_limit]
        if not self.prior.enabled:  # with the prior, ctrl also carries the PD's constant part: unclipped
            self.model.actuator_ctrlrange[:] = [-self.torque_limit, self.torque_limit]
        self.on_change()

    def ctrl(self, actions: Array, swing: Array | None = None) -> Array:
        """The actuator inputs (N, 12) for clipped policy actions (N, 12), held over the policy step;
        `swing` (N, 4) bool, the legs the gait's reference has in the air (when follows_gait)."""
        c = self.control
        if c.mode == "torque":
            xp = namespace(actions)
            tau = xp.clip(self._feedforward + c.action_scale * actions, -self.torque_limit, self.torque_limit)
            if self.prior_weight:  # the PD prior's constant part; its q and qdot parts are in the actuators
                target = self._stance
                if swing is not None:
                    target = target + xp.astype(swing[:, self._leg_of_joint], xp.float64) * self._swing_offset
                tau = tau + self.prior_weight * self.prior.kp * target
            return tau
        return self._stance + c.action_scale * actions

    def log(self) -> dict[str, float]:
        """The schedules' current values, for TensorBoard (only those that are on)."""
        out = {}
        if self.prior.enabled:
            out["Control/prior_weight"] = self.prior_weight
        if self.control.torque_limit.enabled:
            out["Control/torque_limit"] = self.torque_limit
        return out


def swing_offset(stance_joints: np.ndarray, flexion: float) -> np.ndarray:
    """(12,) the joint offsets that lift a leg from the stance: the knee flexed by `flexion` and the
    hip by half of it, each in the direction its stance angle already bends (ANYmal's knees form an X,
    so the signs differ front and hind); the foot then stays under the hip while it rises."""
    bend = np.sign(stance_joints.reshape(4, 3))
    return (flexion * bend * np.array([0.0, 0.5, 1.0])).reshape(12)
