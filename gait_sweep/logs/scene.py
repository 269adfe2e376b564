"""What Foxglove's 3D panel draws from a gait_sweep MCAP log, as foxglove.SceneUpdate messages.

- `robot_entities`: every collision shape of the model as the primitive it is (the base cylinder,
  hip and foot spheres, thigh and shank capsules as a cylinder with two sphere caps), one entity per
  body in that body's /tf frame (`env<k>/<body>`), frame-locked so it moves with the transforms.
- `floor_entity`: the floor plane as a thin slab in the world frame.
- `arrow_entities`: per step, the floor's push on each foot in contact (world axes, from the foot
  contact sensors) and the commanded against the measured base velocity, drawn on the base.

Schemas are Foxglove's published JSON schemas (@foxglove/schemas 2.1.0, MIT licence), shipped in
gait_sweep/foxglove/ and written into every log, so Foxglove and any JSON-schema validator read the
messages as what they are.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import mujoco
import numpy as np

SCHEMA_DIR = Path(__file__).parent / "foxglove"
FORCE_M_PER_N = 0.001  # a foot carrying the robot's weight (~490 N) gets a ~0.5 m arrow
VELOCITY_M_PER_MPS = 0.5  # 1 m/s is drawn as 0.5 m
FLOOR_SIZE_M = 40.0

GREY = {"r": 0.62, "g": 0.64, "b": 0.68, "a": 1.0}
DARK = {"r": 0.15, "g": 0.15, "b": 0.17, "a": 1.0}
FLOOR = {"r": 0.80, "g": 0.80, "b": 0.78, "a": 1.0}
FORCE = {"r": 0.95, "g": 0.45, "b": 0.10, "a": 1.0}
COMMAND = {"r": 0.20, "g": 0.75, "b": 0.30, "a": 0.9}
MEASURED = {"r": 0.15, "g": 0.45, "b": 0.95, "a": 0.9}


@cache
def published_schema(name: str) -> dict:
    """Foxglove's JSON schema of `name` (e.g. "foxglove.SceneUpdate")."""
    return json.loads((SCHEMA_DIR / f"{name}.json").read_text())


def _pose(position=(0.0, 0.0, 0.0), quat_wxyz=(1.0, 0.0, 0.0, 0.0)) -> dict:
    w, x, y, z = (float(v) for v in quat_wxyz)
    px, py, pz = (float(v) for v in position)
    return {"position": {"x": px, "y": py, "z": pz}, "orientation": {"x": x, "y": y, "z": z, "w": w}}


def _vec(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _entity(entity_id: str, frame: str, stamp: dict, frame_locked: bool, **primitives) -> dict:
    out = {"timestamp": stamp, "frame_id": frame, "id": entity_id, "lifetime": {"sec": 0, "nsec": 0},
           "frame_locked": frame_locked, "metadata": []}
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        out[kind] = primitives.get(kind, [])
    return out


def scene_update(entities: list[dict]) -> dict:
    return {"deletions": [], "entities": entities}


def _geom_primitives(m: mujoco.MjModel, g: int) -> tuple[list[dict], list[dict], list[dict]]:
    """(spheres, cylinders, cubes) of one geom, posed in its body's frame."""
    kind, size = mujoco.mjtGeom(int(m.geom_type[g])), m.geom_size[g]
    pos, quat = m.geom_pos[g], m.geom_quat[g]
    color = DARK if m.geom(g).name.endswith("FOOT") else GREY
    T = mujoco.mjtGeom
    if kind == T.mjGEOM_SPHERE:
        d = 2 * size[0]
        return [{"pose": _pose(pos, quat), "size": _vec([d, d, d]), "color": color}], [], []
    if kind in (T.mjGEOM_CYLINDER, T.mjGEOM_CAPSULE):
        r, half = size[0], size[1]
        cyl = [{"pose": _pose(pos, quat), "size": _vec([2 * r, 2 * r, 2 * half]), "bottom_scale": 1.0,
                "top_scale": 1.0, "color": color}]
        if kind == T.mjGEOM_CYLINDER:
            return [], cyl, []
        axis = np.zeros(3)
        mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, half]), quat)  # the capsule's axis, body frame
        caps = [{"pose": _pose(pos + s * axis, quat), "size": _vec([2 * r] * 3), "color": color} for s in (-1, 1)]
        return caps, cyl, []
    if kind == T.mjGEOM_BOX:
        return [], [], [{"pose": _pose(pos, quat), "size": _vec(2 * size), "color": color}]
    return [], [], []  # the floor plane is drawn by floor_entity


def robot_entities(m: mujoco.MjModel, prefix: str, stamp: dict) -> list[dict]:
    """One frame-locked entity per body that has shapes, in the /tf frame `<prefix>/<body>`."""
    entities = []
    for b in range(1, m.nbody):
        spheres, cylinders, cubes = [], [], []
        for g in np.flatnonzero(m.geom_bodyid == b):
            s, c, k = _geom_primitives(m, int(g))
            spheres += s
            cylinders += c
            cubes += k
        if spheres or cylinders or cubes:
            frame = f"{prefix}/{m.body(b).name}"
            entities.append(_entity(frame, frame, stamp, True, spheres=spheres, cylinders=cylinders, cubes=cubes))
    return entities


def floor_entity(stamp: dict) -> dict:
    slab = {"pose": _pose((0.0, 0.0, -0.005)), "size": _vec([FLOOR_SIZE_M, FLOOR_SIZE_M, 0.01]), "color": FLOOR}
    return _entity("floor", "world", stamp, False, cubes=[slab])


def _arrow(origin, vector, color: dict, diameter: float) -> dict | None:
    """An arrow from `origin` along `vector` (its length is the vector's); None when it is too short to draw."""
    v = np.asarray(vector, dtype=float)
    length = float(np.linalg.norm(v))
    if length < 1e-3:
        return None
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, v / length)  # a rotation taking z onto v; the arrow points along its pose's x
    rz_to_x = np.array([np.sqrt(0.5), 0.0, -np.sqrt(0.5), 0.0])  # x -> z
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, q, rz_to_x)
    head = min(0.3 * length, 4 * diameter)
    return {"pose": _pose(origin, quat), "shaft_length": length - head, "shaft_diameter": diameter,
            "head_length": head, "head_diameter": 2.5 * diameter, "color": color}


def arrow_entities(prefix: str, stamp: dict, foot_position: np.ndarray, foot_force: np.ndarray,
                   contact: np.ndarray, command: np.ndarray, lin_vel: np.ndarray) -> list[dict]:
    """This step's arrows for one env: ground reaction per foot in contact (world frame; the contact
    sensor's net force is the foot's push on the floor, so it is negated) and, on the base, the
    commanded (vx, vy) against the measured base-frame velocity."""
    forces = [_arrow(p, -FORCE_M_PER_N * f, FORCE, 0.02) for p, f, on in zip(foot_position, foot_force, contact) if on]
    above = (0.0, 0.0, 0.15)
    velocity = [_arrow(above, VELOCITY_M_PER_MPS * np.array([command[0], command[1], 0.0]), COMMAND, 0.03),
                _arrow(above, VELOCITY_M_PER_MPS * np.array([lin_vel[0], lin_vel[1], 0.0]), MEASURED, 0.03)]
    return [_entity(f"{prefix}/contact_forces", "world", stamp, False, arrows=[a for a in forces if a]),
            _entity(f"{prefix}/velocity", f"{prefix}/base", stamp, True, arrows=[a for a in velocity if a])]
