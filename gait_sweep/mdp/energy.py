"""Actuator energy (eq. 23) and Cost of Transport (eq. 21), Section 4 of the paper.

The paper estimates the energy the 12 joint actuators spend as the work of the applied joint torques,
accumulated at physics rate:

    E_i = E_{i-1} + F_{i-1} . (q_i - q_{i-1})        (eq. 23, summed over the joints)

where F_{i-1} is the torque applied during physics step i-1 -> i and q the joint positions. That sum is
signed: a joint braking a swinging leg does negative work, which cancels positive work elsewhere (as if
every actuator recuperated perfectly). Two other common definitions are provided, each named:

    signed    sum_j tau_j dq_j                  the paper's estimate, used by the tables by default
    positive  sum_j max(tau_j dq_j, 0)          positive work only: braking is free but recovers nothing
    absolute  sum_j |tau_j dq_j|                sum |tau qdot| dt: braking costs as much as driving

The per-joint clipping (not per-robot) follows the usual reading of "positive mechanical work": one
leg's braking cannot pay for another leg's driving.

    CoT = E / (m g d)                               (eq. 21)

with m the robot's total mass and d the horizontal distance between start and end. A run that travels
(almost) nowhere has no CoT: `cost_of_transport` returns None ("not defined"), never inf.
"""

from __future__ import annotations

import numpy as np

from gait_sweep.sim.arrays import namespace

ENERGY_DEFINITIONS = ("signed", "positive", "absolute")
GRAVITY = 9.81
MIN_DISTANCE_M = 0.05  # below this a CoT would be a ratio of noise to noise


def joint_work(torque: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Per-joint work F_{i-1} (q_i - q_{i-1}) of eq. 23, elementwise over any batch shape."""
    return torque * dq


def actuator_energy(torque: np.ndarray, dq: np.ndarray, definition: str = "signed") -> np.ndarray:
    """Eq. 23's increment over the last axis (the joints) under one energy definition.

    torque, dq: (..., joints) torques applied during each physics step and the joint displacement it
    produced; the result has shape (...). Sum over the step axis to accumulate E.
    """
    xp = namespace(torque, dq)
    w = joint_work(torque, dq)
    if definition == "signed":
        return xp.sum(w, axis=-1)
    if definition == "positive":
        return xp.sum(xp.maximum(w, 0.0), axis=-1)
    if definition == "absolute":
        return xp.sum(xp.abs(w), axis=-1)
    raise ValueError(f"energy definition: one of {ENERGY_DEFINITIONS}, got {definition!r}")


def actuator_energies(torque: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """All definitions at once: (..., len(ENERGY_DEFINITIONS)) in ENERGY_DEFINITIONS order (numpy
    arrays or torch tensors)."""
    xp = namespace(torque, dq)
    w = joint_work(torque, dq)
    return xp.stack([xp.sum(w, axis=-1), xp.sum(xp.maximum(w, 0.0), axis=-1), xp.sum(xp.abs(w), axis=-1)],
                    axis=-1)


def cost_of_transport(energy: float, mass: float, distance: float, gravity: float = GRAVITY,
                      min_distance: float = MIN_DISTANCE_M) -> float | None:
    """Eq. 21, CoT = E / (m g d); None ("not defined") when the robot travelled less than min_distance."""
    if not np.isfinite(distance) or distance < min_distance:
        return None
    return float(energy / (mass * gravity * distance))


def logged_energy(start_joint_position: np.ndarray, substep_torque: np.ndarray,
                  substep_position: np.ndarray, definition: str = "signed") -> float:
    """Eq. 23 recomputed from a per-step log (gait_sweep.logs.mcap_log): the joint positions at the episode's
    start (J,) and, for every physics step in order, the applied torque and the resulting position (S, J)."""
    q = np.vstack([np.asarray(start_joint_position)[None], np.asarray(substep_position)])
    return float(actuator_energy(np.asarray(substep_torque), np.diff(q, axis=0), definition).sum())
