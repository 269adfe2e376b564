"""Foxglove's 3D panel: every foxglove.* message of a real log validates against Foxglove's published
JSON schema, every scene entity hangs off a frame that /tf publishes, the robot is drawn as the
primitives of its model, and the arrows point the way the physics pushes."""

from __future__ import annotations

import json

import jsonschema
import mujoco
import numpy as np
import pytest
import torch

from gait_sweep.logs.mcap_log import McapLog, read_mcap
from gait_sweep.logs.scene import SCHEMA_DIR, published_schema
from gait_sweep.logs.steplog import StepLogger


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """Two envs of a real GaitEnv, zero actions for 30 steps (the robot stands on its PD stance) in
    episodes of 0.4 s (20 steps: a second episode begins), logged to a real MCAP file and read back."""
    from gait_sweep.config import compose_config
    from gait_sweep.sim.env import GaitEnv

    cfg = compose_config(["env.nthread=1", "env.episode_length_s=0.4"])
    env = GaitEnv(cfg, 2)
    path = tmp_path_factory.mktemp("scene") / "scene.mcap"
    log = McapLog(path)
    env.reset()
    StepLogger(env, log, [0, 1])
    for _ in range(30):
        env.step(torch.zeros(2, 12))
    log.close()
    model = env.model
    env.close()
    return read_mcap(path), model


def _validator(name: str):
    schema = published_schema(name)
    return jsonschema.validators.validator_for(schema)(schema)


def test_every_foxglove_message_validates_against_the_published_schema(logged):
    log, _ = logged
    names = {s for s in log.schemas.values() if s.startswith("foxglove.")}
    assert names == {"foxglove.FrameTransform", "foxglove.SceneUpdate"}
    assert {p.stem for p in SCHEMA_DIR.glob("*.json")} == names
    for topic, schema in log.schemas.items():
        if schema in names:
            check = _validator(schema)
            for msg in log.topic(topic):
                check.validate(msg)


def test_a_message_off_the_schema_is_caught():
    check = _validator("foxglove.SceneUpdate")
    with pytest.raises(jsonschema.ValidationError):
        check.validate({"deletions": [], "entities": [{"id": "x", "frame_id": "world"}]})  # primitives missing


def test_every_scene_entity_frame_is_published_in_tf(logged):
    log, _ = logged
    tf = log.topic("/tf")
    frames = {m["child_frame_id"] for m in tf} | {m["parent_frame_id"] for m in tf}
    for topic, schema in log.schemas.items():
        if schema == "foxglove.SceneUpdate":
            for msg in log.topic(topic):
                for e in msg["entities"]:
                    assert e["frame_id"] in frames, (topic, e["id"], e["frame_id"])


def test_the_robot_is_drawn_as_its_model_primitives(logged):
    log, model = logged
    robot = log.topic("/env0/robot")
    assert len(robot) == 2 and len(log.topic("/env0/episode")) == 2  # once per episode
    entities = {e["id"]: e for e in robot[0]["entities"]}
    assert set(entities) == {f"env0/{model.body(b).name}" for b in range(1, model.nbody)}
    assert all(e["frame_locked"] and e["frame_id"] == e["id"] for e in entities.values())
    base, thigh, shank = entities["env0/base"], entities["env0/LF_THIGH"], entities["env0/LF_SHANK"]
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "base")
    assert len(base["cylinders"]) == 1 and base["cylinders"][0]["size"]["z"] == pytest.approx(2 * model.geom_size[g][1])
    assert len(thigh["cylinders"]) == 1 and len(thigh["spheres"]) == 2  # a capsule: cylinder and two caps
    assert len(shank["cylinders"]) == 1 and len(shank["spheres"]) == 3  # the shank's capsule and the foot
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "LF_THIGH")
    caps = np.array([[s["pose"]["position"][k] for k in "xyz"] for s in thigh["spheres"]])
    assert np.linalg.norm(caps[0] - caps[1]) == pytest.approx(2 * model.geom_size[g][1], rel=1e-6)
    assert np.allclose(caps.mean(axis=0), model.geom_pos[g])
    floor = log.topic("/floor")
    assert len(floor) == 1 and floor[0]["entities"][0]["frame_id"] == "world"


def _arrow_direction(arrow: dict) -> np.ndarray:
    o = arrow["pose"]["orientation"]
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.array([1.0, 0.0, 0.0]), np.array([o["w"], o["x"], o["y"], o["z"]]))
    return out


def test_ground_reaction_arrows_push_up_at_the_feet_and_velocity_arrows_sit_on_the_base(logged):
    log, _ = logged
    arrows, steps = log.topic("/env0/arrows"), log.topic("/env0/step")
    assert len(arrows) == len(steps) == 30
    last, step = arrows[-1]["entities"], steps[-1]
    forces = next(e for e in last if e["id"] == "env0/contact_forces")
    assert len(forces["arrows"]) == sum(step["feet"]["contact"]) >= 3  # standing: a reaction per foot down
    for a in forces["arrows"]:
        assert _arrow_direction(a)[2] > 0.8  # the floor pushes the foot up
        tip = a["shaft_length"] + a["head_length"]
        assert 0.05 < tip < 0.5  # a 1 mm/N arrow for a share of ~490 N
    feet = np.array(step["feet"]["position"])[np.array(step["feet"]["contact"])]
    starts = np.array([[a["pose"]["position"][k] for k in "xyz"] for a in forces["arrows"]])
    assert np.allclose(starts, feet)
    velocity = next(e for e in last if e["id"] == "env0/velocity")
    assert velocity["frame_id"] == "env0/base" and velocity["frame_locked"]


def test_the_schemas_shipped_are_foxgloves():
    for path in SCHEMA_DIR.glob("*.json"):
        schema = json.loads(path.read_text())
        assert schema["title"] == path.stem and "Generated by https://github.com/foxglove" in schema["$comment"]


def test_the_committed_layout_is_current_and_reads_fields_the_log_has(logged):
    import re
    from pathlib import Path

    from gait_sweep.logs.foxglove_layout import build_layout, message_paths

    committed = json.loads((Path(__file__).parents[1] / "docs" / "foxglove" / "layout.json").read_text())
    assert committed == build_layout(0)  # regenerate: python -m gait_sweep.logs.foxglove_layout --out docs/foxglove/layout.json
    log, _ = logged
    panel = committed["configById"]["3D!robot"]
    assert set(panel["topics"]) <= set(log.messages) and panel["followTf"] in {m["child_frame_id"] for m in log.topic("/tf")}
    paths = message_paths(committed)
    assert len(paths) == 2 + 12 + 3 + 8
    for path in paths:
        topic, rest = path.split(".", 1)
        value = log.topic(topic)[-1]
        for part in rest.split("."):
            name, index = re.fullmatch(r"(\w+)(?:\[(\d+)\])?", part).groups()
            value = value[name] if index is None else value[name][int(index)]
        assert isinstance(value, (int, float, bool)), path
