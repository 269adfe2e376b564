"""Batched rigid-body rotations over (N, ...) numpy rows: what the env needs from quaternions."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # np.cross spends more time normalising axes than multiplying for (N, 3) rows
    out = np.empty_like(b)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def quat_rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate world vectors v (N, 3) into the frames of unit quaternions q (N, 4, w x y z)."""
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * cross(u, v)
    return v - w * t + cross(u, t)


def yaw_sin_cos(q: np.ndarray) -> np.ndarray:
    """(N, 2): sin and cos of the yaw of unit quaternions q (N, 4, w x y z), the yaw of quat_to_rpy,
    without the arctangent (both are the normalised arguments of its atan2)."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    s, c = 2 * (w * z + x * y), 1 - 2 * (y * y + z * z)
    return np.stack([s, c], axis=1) / np.hypot(s, c)[:, None]


def quat_to_rpy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def squared_norm(v: np.ndarray) -> np.ndarray:
    """|v|^2 over a short last axis (a foot's 2 or 3 velocity components), summed in index order:
    np.sum over so short an axis costs more in setup than in arithmetic."""
    out = v[..., 0] * v[..., 0]
    for i in range(1, v.shape[-1]):
        out += v[..., i] * v[..., i]
    return out
