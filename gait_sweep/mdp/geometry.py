"""Batched rigid-body rotations over (N, ...) rows: what the env needs from quaternions.

Every function takes numpy arrays or torch tensors (gait_sweep.sim.arrays) and returns the same kind.
"""

from __future__ import annotations

from gait_sweep.sim.arrays import namespace


def cross(a, b):
    # np.cross spends more time normalising axes than multiplying for (N, 3) rows
    xp = namespace(a, b)
    return xp.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def quat_rotate_inverse(q, v):
    """Rotate world vectors v (N, 3) into the frames of unit quaternions q (N, 4, w x y z)."""
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * cross(u, v)
    return v - w * t + cross(u, t)


def yaw_sin_cos(q):
    """(N, 2): sin and cos of the yaw of unit quaternions q (N, 4, w x y z), the yaw of quat_to_rpy,
    without the arctangent (both are the normalised arguments of its atan2)."""
    xp = namespace(q)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    s, c = 2 * (w * z + x * y), 1 - 2 * (y * y + z * z)
    return xp.stack([s, c], axis=1) / xp.hypot(s, c)[:, None]


def quat_to_rpy(q):
    xp = namespace(q)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = xp.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = xp.asin(xp.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = xp.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def squared_norm(v):
    """|v|^2 over a short last axis (a foot's 2 or 3 velocity components), summed in index order:
    a sum over so short an axis costs more in setup than in arithmetic."""
    out = v[..., 0] * v[..., 0]
    for i in range(1, v.shape[-1]):
        out = out + v[..., i] * v[..., i]
    return out
