"""A PPO run started from an exported policy's actor (train.init_policy): fine-tuning a distilled
student with the usual rewards, or training any committed policy further under other settings.

The actor's weights are read from the policy.onnx graph (the exporter keeps the MLP's parameter names)
and its observation normaliser from the sidecar, so a committed policy is enough: no checkpoint. The
critic, the action noise (ppo.init_noise_std) and the optimiser start fresh. It applies to a fresh run
only; a resumed one continues from its own checkpoint.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from gait_sweep.config import Config, ConfigError

KEY = "train.init_policy"


@dataclass(frozen=True)
class InitPolicy:
    sidecar: Path
    onnx: Path
    config_hash: str
    weights: dict[str, np.ndarray]  # the actor's MLP parameters by state_dict name
    mean: np.ndarray  # the observation normaliser's
    std: np.ndarray
    samples: int  # what its training saw: the normaliser continues as if it had seen them


def read_init_policy(cfg: Config) -> InitPolicy:
    """The exported policy of train.init_policy, checked against the run: the same action space, steps,
    robot, observation terms and actor shape. A ConfigError names train.init_policy and the sidecar."""
    from gait_sweep.policy.export import load_one_exported
    from gait_sweep.run.distill import gait_timing, shared_fields
    from gait_sweep.run.job import config_hash
    from gait_sweep.sim import observations

    tcfg, sidecar, onnx_path = load_one_exported(KEY, Path(cfg.train.init_policy))
    want, have = shared_fields(cfg), shared_fields(tcfg)
    want.update(_actor_shape(cfg))
    have.update(_actor_shape(tcfg))
    if cfg.gait.has_reference and tcfg.gait.has_reference:
        want.update(gait_timing(cfg.gait))
        have.update(gait_timing(tcfg.gait))
    for name, value in want.items():  # the timing keys agree once gait.mode, the first of them, does
        if have[name] != value:
            raise ConfigError(f"{KEY}: {sidecar}: {name} is {have[name]!r}, this run's is {value!r}")
    ours = {k: s.stop - s.start for k, s in observations.layout(cfg).items()}
    theirs = {k: s.stop - s.start for k, s in observations.layout(tcfg).items()}
    for name, width in ours.items():
        if theirs[name] != width:
            raise ConfigError(f"{KEY}: {sidecar}: observation {name}: {theirs[name]} wide, this run's is {width}")
    if tcfg.env.gait_slots != cfg.env.gait_slots:  # as wide, but a column would stand for another gait
        raise ConfigError(f"{KEY}: {sidecar}: env.gait_slots is {tcfg.env.gait_slots}, this run's is {cfg.env.gait_slots}")
    weights, mean, std = graph_actor(KEY, sidecar, onnx_path)
    t = tcfg.train
    return InitPolicy(sidecar, onnx_path, config_hash(tcfg), weights, mean, std,
                      t.max_iterations * t.num_envs * t.num_steps_per_env)


def graph_actor(key: str, sidecar: Path, onnx_path: Path) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """An exported policy's actor: its MLP parameters by state_dict name (from the policy.onnx graph) and
    its observation normaliser's mean and std (from the sidecar); a ConfigError names key and the sidecar."""
    import onnx
    from onnx import numpy_helper

    side = json.loads(sidecar.read_text())["observation"]["normaliser"]
    if not side:
        raise ConfigError(f"{key}: {sidecar}: observation.normaliser: none, but this run's actor normalises")
    graph = onnx.load(str(onnx_path)).graph
    weights = {i.name: numpy_helper.to_array(i) for i in graph.initializer if i.name.startswith("mlp.")}
    return weights, np.asarray(side["mean"], dtype=np.float32), np.asarray(side["std"], dtype=np.float32)


def _actor_shape(cfg: Config) -> dict:
    p = cfg.ppo
    return {"ppo.actor_hidden_dims": list(p.actor_hidden_dims), "ppo.activation": p.activation,
            "ppo.actor_experts": p.actor_experts, "ppo.actor_gate_hidden_dims": list(p.actor_gate_hidden_dims),
            "ppo.actor_heads": p.actor_heads}


def start_actor(actor: torch.nn.Module, init: InitPolicy) -> None:
    """Load the exported policy into the runner's actor (rsl-rl's MLPModel): every MLP parameter, and the
    normaliser's statistics; the action distribution keeps its own initial std."""
    state = actor.state_dict()
    mlp = {k for k in state if k.startswith("mlp.")}
    if mlp != set(init.weights):
        missing = sorted(mlp - set(init.weights)) or sorted(set(init.weights) - mlp)
        raise ConfigError(f"{KEY}: {init.onnx}: the graph does not hold the actor's parameters by name "
                          f"({', '.join(missing[:3])})")
    for k in mlp:
        state[k] = torch.tensor(np.array(init.weights[k]), dtype=state[k].dtype).reshape(state[k].shape)
    mean, std = torch.as_tensor(init.mean)[None, :], torch.as_tensor(init.std)[None, :]
    state.update({"obs_normalizer._mean": mean, "obs_normalizer._std": std, "obs_normalizer._var": std ** 2,
                  "obs_normalizer.count": torch.tensor(init.samples, dtype=torch.long)})
    actor.load_state_dict(state)


def init_record(init: InitPolicy) -> str:
    """RUN_DIR/init_policy.json: what the actor started from, with its config hash and its ONNX file's
    sha256, so that the run says so after the policy's folder has moved."""
    return json.dumps({"sidecar": str(init.sidecar), "config_hash": init.config_hash,
                       "onnx_sha256": hashlib.sha256(init.onnx.read_bytes()).hexdigest()}, indent=2)
