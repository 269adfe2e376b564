"""The mixture-of-experts actor (ppo.actor_experts): its output is the gate's blend of its experts, it
exports to one ONNX graph that acts as the torch policy, it is a config of its own (hashed, checked with
its field named) and a policy of one shape never starts an actor of the other."""

from __future__ import annotations

import json

import numpy as np
import onnxruntime as ort
import pandas as pd
import pytest
import torch

from gait_sweep.config import ConfigError, compose_config
from gait_sweep.policy.mixture import Mixture

MIXTURE = ["train=smoke", "gait=trot", "control=torque", "control.prior.end_iteration=1", "ppo.actor_experts=3"]


def test_the_output_is_the_gates_blend_of_the_experts():
    torch.manual_seed(0)
    net = Mixture(7, 5, [16, 8], "elu", experts=3, gate_hidden_dims=[4])
    x = torch.randn(10, 7)
    with torch.no_grad():
        w = net.weights(x)
        by_hand = sum(w[:, k:k + 1] * net.experts[k](x) for k in range(3))
        torch.testing.assert_close(net(x), by_hand)
    torch.testing.assert_close(w.sum(dim=1), torch.ones(10))
    assert w.shape == (10, 3) and (w > 0).all()


def test_the_actor_is_a_mixture_and_the_critic_one_mlp():
    from gait_sweep.run.train import runner_config

    cfg = runner_config(compose_config(MIXTURE))
    assert cfg["actor"]["class_name"] == "gait_sweep.policy.mixture:MixtureModel"
    assert (cfg["actor"]["experts"], cfg["actor"]["gate_hidden_dims"]) == (3, [64])
    assert cfg["critic"]["class_name"] == "MLPModel" and "experts" not in cfg["critic"]
    assert runner_config(compose_config(["gait=trot"]))["actor"]["class_name"] == "MLPModel"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from test_export import exported_policy

    return exported_policy(MIXTURE, tmp_path_factory.mktemp("mixture"))


def _onnx_actions(onnx_path, obs: np.ndarray) -> np.ndarray:
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    return session.run(None, {session.get_inputs()[0].name: obs})[0]


def test_an_exported_mixture_acts_as_the_torch_policy(exported):
    from test_export import torch_actions

    cfg, ckpt, files = exported
    assert any(k.startswith("mlp.experts.2.") for k in torch.load(ckpt, weights_only=True)["actor_state_dict"])
    side = json.loads(files["sidecar"].read_text())
    obs = (np.random.default_rng(0).normal(size=(32, side["observation"]["size"])) * 2).astype(np.float32)
    np.testing.assert_allclose(_onnx_actions(files["onnx"], obs), torch_actions(cfg, ckpt, obs), atol=1e-5, rtol=0)
    assert side["config"]["ppo"]["actor_experts"] == 3


def test_an_exported_mixture_starts_a_mixture_actor_that_acts_as_its_graph(exported):
    from tensordict import TensorDict

    from gait_sweep.run.train import make_runner
    from gait_sweep.run.warmstart import read_init_policy, start_actor

    files = exported[2]
    cfg = compose_config(["train=finetune", "gait=trot", "control=torque", "ppo.actor_experts=3",
                          f"train.init_policy={files['onnx'].parent}"])
    runner, env = make_runner(cfg, run_dir=None, num_envs=2)
    obs = (np.random.default_rng(1).normal(size=(32, env.obs_dim)) * 2).astype(np.float32)
    env.close()
    actor = runner.alg.get_policy()
    start_actor(actor, read_init_policy(cfg))
    with torch.inference_mode():
        ours = actor(TensorDict({"policy": torch.as_tensor(obs)}, batch_size=[len(obs)])).numpy()
    np.testing.assert_allclose(ours, _onnx_actions(files["onnx"], obs), atol=1e-5, rtol=0)


@pytest.mark.parametrize("override, message", [
    ("ppo.actor_experts=1", "ppo.actor_experts: 1 is one MLP with a gate that always says 1"),
    ("ppo.actor_experts=-2", "ppo.actor_experts: must be >= 0"),
    ("ppo.actor_gate_hidden_dims=[]", "ppo.actor_gate_hidden_dims: a non-empty list of positive layer widths"),
])
def test_a_bad_mixture_is_one_line_naming_its_field(override, message):
    with pytest.raises(ConfigError, match=message):
        compose_config(["gait=trot", override])


def test_the_mixture_is_hashed_and_the_plain_actor_keeps_its_hash():
    from gait_sweep.run.job import config_hash

    plain = config_hash(compose_config(["gait=trot"]))
    assert config_hash(compose_config(["gait=trot", "ppo.actor_experts=0"])) == plain
    assert config_hash(compose_config(["gait=trot", "ppo.actor_experts=2"])) != plain
    assert config_hash(compose_config(["gait=trot", "ppo.actor_experts=2", "ppo.actor_gate_hidden_dims=[32]"])) != \
        config_hash(compose_config(["gait=trot", "ppo.actor_experts=2"]))


def test_a_plain_policy_does_not_start_a_mixture():
    from test_warmstart import POLICY, finetune

    from gait_sweep.run.warmstart import read_init_policy

    with pytest.raises(ConfigError) as err:
        read_init_policy(finetune("ppo.actor_experts=2"))
    assert str(err.value).startswith(f"train.init_policy: {POLICY / 'policy.json'}: ppo.actor_experts is 0, "
                                     "this run's is 2")


def test_gate_use_reads_the_gate_of_every_gait_at_every_command(tmp_path):
    from test_export import _checkpoint

    from gait_sweep.policy.export import export_policy
    from studies.gate_use import main

    cfg = compose_config([*MIXTURE, "gait=all", "gait.gaits=[trot,pace]", "control.prior.kp=0", "control.prior.kd=0"])
    export_policy(cfg, _checkpoint(cfg, tmp_path / "model_0.pt"), tmp_path / "policy")
    assert main([str(tmp_path / "policy"), "--duration", "0.3", "--out", str(tmp_path / "out")]) == 0
    table = pd.read_csv(tmp_path / "out" / "gate_use.csv")
    assert list(zip(table["gait"], table["vx"])) == [(g, v) for g in ("trot", "pace") for v in (1.0, 2.0, 3.0)]
    assert table[["w0", "w1", "w2"]].sum(axis=1).to_numpy() == pytest.approx(1.0)
    assert table[["top0", "top1", "top2"]].sum(axis=1).to_numpy() == pytest.approx(1.0)
    assert ((table["steps"] > 0) & (table["steps"] <= 5 * 15)).all()  # 5 episodes of 15 policy steps at most
    assert f"| {tmp_path.name}/policy | trot | 1.0 |" in (tmp_path / "out" / "gate_use.md").read_text()


def test_gate_use_refuses_one_mlp_in_one_line(capsys):
    from test_warmstart import POLICY

    from gait_sweep.cli import dispatch

    assert dispatch(["gate-use", str(POLICY)]) == 2
    assert capsys.readouterr().err.strip() == (f"error: {POLICY / 'policy.json'}: ppo.actor_experts: 0, one MLP; "
                                               "gate-use reads a mixture's gate")
