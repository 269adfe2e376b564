"""The per-gait-heads actor (ppo.actor_heads): each row's output is its gait's head on the shared trunk,
chosen by the gait slot of the normalised observation of a real env; it exports to one ONNX graph that
acts as the torch policy, is a config of its own (hashed, checked with its field named) and a policy of
one shape never starts an actor of the other."""

from __future__ import annotations

import numpy as np
import onnxruntime as ort
import pytest
import torch
from tensordict import TensorDict

from gait_sweep.config import ConfigError, compose_config
from gait_sweep.policy.heads import Heads

HEADS = ["train=smoke", "gait=all", "gait.gaits=[trot,pace,half_bound]", "env.gait_slots=[trot,pace,half_bound]",
         "control=torque", "control.prior.end_iteration=1", "ppo.actor_heads=true"]


def test_each_row_gets_its_own_gaits_head_and_a_row_of_no_slot_their_mean():
    torch.manual_seed(0)
    net = Heads(7, 5, [16, 8], "elu", slot_columns=(4, 7))
    x = torch.randn(6, 7)
    x[:, 4:] = torch.tensor([[1.2, -0.4, -0.3], [-0.6, 0.9, -0.3], [-0.6, -0.4, 2.0],
                             [-0.6, 0.9, -0.3], [-0.6, -0.4, -0.3], [1.2, -0.4, -0.3]])
    with torch.no_grad():
        every = net.every_head(x)
        out = net(x)
    for row, head in enumerate([0, 1, 2, 1]):
        torch.testing.assert_close(out[row], every[row, head])
    torch.testing.assert_close(out[4], every[4].mean(dim=0))
    torch.testing.assert_close(out[5], every[5, 0])


def test_the_heads_follow_each_envs_gait_through_the_normaliser():
    """In a runner whose normaliser has seen the env's observations, every env's chosen head is its gait."""
    from gait_sweep.run.train import make_runner, runner_config

    cfg = compose_config(HEADS)
    assert runner_config(cfg)["actor"]["class_name"] == "gait_sweep.policy.heads:HeadsModel"
    assert runner_config(cfg)["actor"]["slot_columns"] == [64, 67]
    assert runner_config(cfg)["critic"]["class_name"] == "MLPModel"
    runner, env = make_runner(cfg, run_dir=None, num_envs=6)
    try:
        env.set_gaits(np.array([0, 1, 2, 2, 1, 0]))
        obs = env.get_observations()
        actor = runner.alg.get_policy()
        actor.update_normalization(obs)
        with torch.no_grad():
            chosen = actor.mlp.choice(actor.get_latent(obs))
        np.testing.assert_array_equal(chosen.numpy(), env.gait_slot())
    finally:
        env.close()


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from test_export import exported_policy

    return exported_policy(HEADS, tmp_path_factory.mktemp("heads"))


def test_an_exported_heads_policy_acts_as_the_torch_policy(exported):
    from test_export import torch_actions

    cfg, ckpt, files = exported
    rng = np.random.default_rng(0)
    obs = (rng.normal(size=(32, 67)) * 2).astype(np.float32)
    obs[:, 64:] = np.eye(3, dtype=np.float32)[rng.integers(0, 3, size=32)]
    session = ort.InferenceSession(str(files["onnx"]), providers=["CPUExecutionProvider"])
    onnx_actions = session.run(None, {session.get_inputs()[0].name: obs})[0]
    np.testing.assert_allclose(onnx_actions, torch_actions(cfg, ckpt, obs), atol=1e-5, rtol=0)


def test_an_exported_heads_policy_starts_a_heads_actor_but_not_a_plain_one(exported):
    from gait_sweep.run.train import make_runner
    from gait_sweep.run.warmstart import read_init_policy, start_actor

    files = exported[2]
    start = ["train=finetune", "gait=all", "gait.gaits=[trot,pace,half_bound]", "env.gait_slots=[trot,pace,half_bound]",
             "control=torque", f"train.init_policy={files['onnx'].parent}"]
    cfg = compose_config([*start, "ppo.actor_heads=true"])
    runner, env = make_runner(cfg, run_dir=None, num_envs=2)
    obs = (np.random.default_rng(1).normal(size=(16, env.obs_dim)) * 2).astype(np.float32)
    env.close()
    actor = runner.alg.get_policy()
    start_actor(actor, read_init_policy(cfg))
    session = ort.InferenceSession(str(files["onnx"]), providers=["CPUExecutionProvider"])
    with torch.inference_mode():
        ours = actor(TensorDict({"policy": torch.as_tensor(obs)}, batch_size=[len(obs)])).numpy()
    np.testing.assert_allclose(ours, session.run(None, {session.get_inputs()[0].name: obs})[0], atol=1e-5, rtol=0)
    with pytest.raises(ConfigError, match="ppo.actor_heads is True, this run's is False"):
        read_init_policy(compose_config(start))


@pytest.mark.parametrize("overrides, message", [
    (["gait=trot", "ppo.actor_heads=true"], "ppo.actor_heads: the heads are chosen by the gait slot, so env.gait_slots"),
    ([*HEADS, "ppo.actor_experts=2"], "ppo.actor_heads: per-gait heads or a mixture of experts"),
])
def test_heads_without_slots_or_beside_a_mixture_are_refused_with_the_field(overrides, message):
    with pytest.raises(ConfigError, match=message):
        compose_config(overrides)


def test_the_heads_are_hashed_and_off_keeps_the_plain_hash():
    from gait_sweep.run.job import config_hash

    plain = compose_config(HEADS[:-1])
    assert config_hash(compose_config([*HEADS[:-1], "ppo.actor_heads=false"])) == config_hash(plain)
    assert config_hash(compose_config(HEADS)) != config_hash(plain)
