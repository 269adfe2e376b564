"""`gait-sweep export RUN_DIR [--checkpoint PATH] [--out DIR]`: a run's policy as files that
outlive the run directory and need none of the training code.

Three files go to DIR (default RUN_DIR/export): policy.onnx (the deterministic actor with its observation
normaliser inside, rsl-rl's own ONNX export), policy.xml (the MuJoCo model it was trained on) and
policy.json, the sidecar that says everything else a runner needs: the observation terms in order with
their widths, the normaliser's statistics, the action's scale, clip and meaning, the control mode with
its gains or torque limit, the policy and physics steps, the gait's contact sequence and tracker, the
joint order, the start pose, the final-evaluation aborts, the sensors a runner reads and the config
hashes. gait_sweep/policy/replay.py runs these three files in plain MuJoCo with onnxruntime;
`gait-sweep evaluate policy.json` evaluates them in the env at any command, physics step or gait.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import logging
import os
import sys
import warnings
from pathlib import Path

import numpy as np
import onnx
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from gait_sweep.config import (
    JOINTS,
    LEGS,
    Config,
    ConfigError,
    config_json,
    eval_decimation,
    joint_names,
    validate,
    with_former_defaults,
)
from gait_sweep.run.job import config_hash
from gait_sweep.run.outcome import OutcomeError
from gait_sweep.run.rundir import (
    CONFIG,
    EXPORT_DIR,
    POLICY_ONNX,
    POLICY_SIDECAR,
    POLICY_XML,
    chosen_checkpoint,
    kept_policy,
    load_run_config,
    write_json,
    write_text,
)
from gait_sweep.run.train import CheckpointError, make_runner
from gait_sweep.sim import observations
from gait_sweep.sim.robot import build_spec, stance_qpos, stance_torques

FORMAT = "gait_sweep.policy/1"
ONNX, XML, SIDECAR = POLICY_ONNX, POLICY_XML, POLICY_SIDECAR
OBS_SCALE = 1.0  # every term enters unscaled; the normaliser in the graph standardises them


def robot_hash(cfg: Config) -> str:
    """The robot's config hash: its YAML's values, whatever else the run set."""
    robot = json.loads(config_json(cfg))["robot"]
    return hashlib.sha256(json.dumps(robot, sort_keys=True).encode()).hexdigest()[:16]


def _gait(cfg: Config) -> dict:
    members = list(cfg.gait.members) if cfg.gait.is_set else [cfg.gait]
    return {"name": cfg.gait.name,
            "members": [{"name": m.name, "sequence": [list(s) for s in m.sequence], "mode": m.mode,
                         "max_skip": m.max_skip, "max_state_s": m.max_state_s, "period_s": m.period_s}
                        for m in members]}


def _action(cfg: Config) -> dict:
    c, peak = cfg.control, cfg.robot.actuators.peak_torque
    out = {"size": len(joint_names()), "scale": c.action_scale, "clip": c.action_clip, "mode": c.mode,
           "stance_joint_pos": stance_qpos(cfg.robot)[7:].tolist()}
    if c.mode == "torque":
        ff = stance_torques(cfg.robot, cfg.env) if c.feedforward == "stance" else np.zeros(12)
        out.update(meaning="ctrl = clip(feedforward + scale * a, -torque_limit, torque_limit), N m, held over the "
                           "policy step", feedforward=ff.tolist(), torque_limit=peak)
    else:
        out.update(meaning="ctrl = stance_joint_pos + scale * a, rad: the model's position actuators apply "
                           "kp (ctrl - q) - kd qdot at every physics step", kp=c.kp, kd=c.kd, torque_limit=peak)
    return out


def _aborts(cfg: Config) -> dict:
    ab = cfg.eval.aborts
    return {"names": list(ab.aborts), "height_below": ab.height_below, "height_above": ab.height_above,
            "yaw_limit_deg": 60.0 if "yaw_60" in ab.aborts else 40.0 if "yaw_40" in ab.aborts else None,
            "grace_steps": ab.grace_steps, "base_height_init": cfg.robot.standing_pose.base_height}


def sidecar(cfg: Config, checkpoint: Path, normaliser: tuple[np.ndarray, np.ndarray] | None) -> dict:
    """The policy.json of a run's policy (module docstring)."""
    cols = observations.layout(cfg)
    terms = [{"name": t.name, "width": t.size(cfg), "columns": [cols[t.name].start, cols[t.name].stop],
              "scale": OBS_SCALE, "doc": t.doc} for t in observations.OBS_TERMS if t.size(cfg)]
    for term in terms:
        if term["name"] == "gait_slot":  # which gait each column stands for
            term["slots"] = list(cfg.env.gait_slots)
    return {
        "format": FORMAT, "onnx": ONNX, "model_xml": XML,
        "checkpoint": checkpoint.name, "config_hash": config_hash(cfg), "robot_config_hash": robot_hash(cfg),
        "observation": {"size": observations.size(cfg), "dtype": "float32", "terms": terms,
                        "normaliser": None if normaliser is None else {
                            "in_graph": True, "mean": normaliser[0].tolist(), "std": normaliser[1].tolist()}},
        "action": _action(cfg),
        "policy_dt": cfg.env.dt, "physics_timestep": cfg.env.timestep, "decimation": cfg.env.decimation,
        # the evaluation's step (eval.physics_timestep): where eval.json's numbers were measured
        "eval_physics_timestep": eval_decimation(cfg)[0],
        "joints": joint_names(), "legs": list(LEGS), "joint_kinds": list(JOINTS),
        "start": {"qpos": stance_qpos(cfg.robot).tolist(), "qvel": "zeros"},
        "gait": _gait(cfg),
        "aborts": _aborts(cfg),
        "sensors": {"joint_torque": [f"{j}_torque" for j in joint_names()],
                    "foot_contact": [f"{leg}_foot_contact" for leg in LEGS], "floor_contacts": "floor_contacts"},
        "foot_radius": cfg.robot.foot.radius,
        "min_distance_m": cfg.eval.min_distance_m,
        "config": json.loads(config_json(cfg)),
    }


def export_policy(cfg: Config, checkpoint: Path, out_dir: Path) -> dict[str, Path]:
    """The three files of the checkpoint's policy in out_dir (module docstring)."""
    runner, env = make_runner(cfg, run_dir=None, num_envs=1)
    try:
        runner.load(str(checkpoint), load_cfg={"actor": True}, strict=True)
        policy = runner.alg.get_policy()
        norm = getattr(policy, "obs_normalizer", None)
        stats = (norm.mean.numpy(), norm.std.numpy()) if hasattr(norm, "mean") else None
        out_dir.mkdir(parents=True, exist_ok=True)
        with _quiet_exporter():
            runner.export_policy_to_onnx(str(out_dir), ONNX)
    finally:
        env.close()
    _inline_weights(out_dir / ONNX)
    write_text(out_dir / XML, build_spec(cfg.robot, cfg.control, cfg.env).to_xml())
    write_json(out_dir / SIDECAR, sidecar(cfg, Path(checkpoint), stats))
    return {"onnx": out_dir / ONNX, "xml": out_dir / XML, "sidecar": out_dir / SIDECAR}


@contextlib.contextmanager
def _quiet_exporter():
    """torch's ONNX exporter warns about optional packages it does not need here (torchvision's ops) and
    logs each optimisation pass."""
    loggers = [logging.getLogger(name) for name in ("torch.onnx", "onnx_ir", "onnxscript")]  # their INFO passes too
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def _inline_weights(path: Path) -> None:
    """One self-contained .onnx whose batch size is free: the exporter may put the weights in a .data file
    beside it, and traces one observation (a batch of 1); the MLP itself holds no batch size."""
    model = onnx.load(str(path))  # reads the external data too
    for value in (*model.graph.input, *model.graph.output):
        value.type.tensor_type.shape.dim[0].dim_param = "batch"
    del model.graph.value_info[:]  # traced intermediate shapes, batch 1 among them
    for node in model.graph.node:  # the exporter's stack traces name files of the machine that exported it
        del node.metadata_props[:]
        node.doc_string = ""
    model.graph.doc_string = ""
    onnx.checker.check_model(model)
    data = [p for p in path.parent.glob(path.name + ".data")]
    tmp = path.with_suffix(".onnx.part")
    onnx.save_model(model, str(tmp), save_as_external_data=False)
    os.replace(tmp, path)
    for p in data:
        p.unlink()


def exported_policies(root: Path) -> list[Path]:
    """The sidecars under `root`: root itself (a policy.json), its own policy.json, or its folders' (a report's
    policies/)."""
    root = Path(root)
    if root.is_file() and root.suffix == ".json":
        return [root]
    if (root / SIDECAR).is_file():
        return [root / SIDECAR]
    return sorted(root.glob(f"*/{SIDECAR}"))


def load_one_exported(key: str, source: Path) -> tuple[Config, Path, Path]:
    """(config, sidecar, onnx) of the one exported policy a config field names (a policy.json or its
    folder); a ConfigError starts with the field."""
    source = Path(source)
    if not source.exists():
        raise ConfigError(f"{key}: {source} does not exist")
    found = exported_policies(source)
    if len(found) != 1:
        raise ConfigError(f"{key}: {source} is not one exported policy (a policy.json or its folder)")
    try:
        cfg, onnx_path = load_exported(found[0])
    except ConfigError as exc:
        raise ConfigError(f"{key}: {exc}") from None
    return cfg, found[0], onnx_path


def load_exported(sidecar_path: Path) -> tuple[Config, Path]:
    """An exported policy's config (the sidecar's, checked like a run's) and its ONNX file; errors name the
    sidecar and the field."""
    path = Path(sidecar_path)
    try:
        side = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not a readable sidecar ({exc})") from None
    if not isinstance(side, dict) or side.get("format") != FORMAT:
        raise ConfigError(f"{path}: format: expected {FORMAT!r}, got {side.get('format') if isinstance(side, dict) else side!r}")
    for key in ("config", "onnx"):
        if key not in side:
            raise ConfigError(f"{path}: {key}: missing")
    try:
        cfg = validate(OmegaConf.merge(OmegaConf.structured(Config), with_former_defaults(OmegaConf.create(side["config"]))))
    except (ConfigError, OmegaConfBaseException) as exc:
        raise ConfigError(f"{path}: config: {str(exc).splitlines()[0]}") from None
    onnx_path = path.parent / side["onnx"]
    if not onnx_path.is_file():
        raise ConfigError(f"{path}: onnx: {onnx_path.name} is not beside it")
    return cfg, onnx_path


def policy_source(source: Path) -> tuple[str, Config, Path]:
    """(name, config, checkpoint or policy.onnx) of a run directory (its chosen checkpoint) or of one
    exported policy (its policy.json or folder; named after its run where it is RUN_DIR/export)."""
    source = Path(source)
    if (source / CONFIG).is_file() and not kept_policy(source):
        return source.name, load_run_config(source), chosen_checkpoint(source)
    sidecars = exported_policies(source)
    if len(sidecars) != 1:
        raise ConfigError(f"{source}: not a run directory or one exported policy (policy.json)")
    cfg, onnx_path = load_exported(sidecars[0])
    folder = sidecars[0].parent
    return (folder.parent.name if folder.name == EXPORT_DIR else folder.name), cfg, onnx_path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep export", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--checkpoint", type=Path, default=None, help="default: the run's chosen checkpoint")
    ap.add_argument("--out", type=Path, default=None, help="default: RUN_DIR/export")
    args = ap.parse_args(argv)
    try:
        cfg = load_run_config(args.run_dir)
        ckpt = args.checkpoint or chosen_checkpoint(args.run_dir)
        files = export_policy(cfg, ckpt, args.out or args.run_dir / EXPORT_DIR)
    except (ConfigError, OutcomeError, CheckpointError, FileNotFoundError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{ckpt.name}: " + ", ".join(str(p) for p in files.values()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
