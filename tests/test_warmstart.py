"""train.init_policy: a PPO actor started from a committed exported policy acts as that policy's ONNX
graph does, a real training starts from it and records it, and a policy that does not fit the run is
refused with the field and the sidecar named."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
import torch
from tensordict import TensorDict

from gait_sweep.config import ConfigError, compose_config
from gait_sweep.run.warmstart import read_init_policy, start_actor

POLICY = Path(__file__).resolve().parents[1] / "docs/results/convergence/policies/trot_100hz_s1"
SMALL = ["train.num_envs=16", "train.num_steps_per_env=8", "train.max_iterations=2", "train.save_interval=1",
         "train.log_envs=0"]


def finetune(*over: str):
    # the policy was trained on the free tracker, before control=torque clocked the gait
    mode = [] if any(o.startswith("gait.mode=") for o in over) else ["gait.mode=free"]
    return compose_config(["train=finetune", "control=torque", "gait=trot", f"train.init_policy={POLICY}",
                           *SMALL, *mode, *over])


def test_the_started_actor_acts_as_the_exported_graph():
    from gait_sweep.run.train import make_runner

    cfg = finetune()
    runner, env = make_runner(cfg, run_dir=None, num_envs=2)
    actor = runner.alg.get_policy()
    obs = np.random.default_rng(0).normal(size=(32, env.obs_dim)).astype(np.float32) * 2
    env.close()
    session = ort.InferenceSession(str(POLICY / "policy.onnx"), providers=["CPUExecutionProvider"])
    theirs = session.run(None, {session.get_inputs()[0].name: obs})[0]

    def ours():
        with torch.inference_mode():
            return actor(TensorDict({"policy": torch.as_tensor(obs)}, batch_size=[len(obs)])).numpy()

    assert np.abs(ours() - theirs).max() > 0.1  # a fresh actor is not the policy
    start_actor(actor, read_init_policy(cfg))
    np.testing.assert_allclose(ours(), theirs, atol=1e-5, rtol=0)
    assert actor.distribution.std_param.detach().numpy() == pytest.approx(0.25)  # its own noise, train=finetune's


@pytest.mark.slow
def test_a_training_starts_from_the_policy_and_records_it(tmp_path, capsys):
    from gait_sweep.run.train import train

    cfg = finetune()
    train(cfg, tmp_path)
    record = json.loads((tmp_path / "init_policy.json").read_text())
    assert record["sidecar"] == str(POLICY / "policy.json") and len(record["onnx_sha256"]) == 64
    assert "actor started from" in capsys.readouterr().out
    train(cfg, tmp_path)  # complete: its own checkpoint, not the policy, is what a rerun reads
    assert "actor started from" not in capsys.readouterr().out


@pytest.mark.parametrize("over, message", [
    (["ppo.actor_hidden_dims=[64,64]"], f"train.init_policy: {POLICY / 'policy.json'}: ppo.actor_hidden_dims is "
                                        "[256, 128, 64], this run's is [64, 64]"),
    (["env.decimation=4", "env.timestep=0.005"], f"train.init_policy: {POLICY / 'policy.json'}: env.timestep is 0.01"),
    (["train.init_policy=/nonexistent/policy"], "train.init_policy: /nonexistent/policy does not exist"),
    (["gait.mode=clocked"], f"train.init_policy: {POLICY / 'policy.json'}: gait.mode is 'free', this run's is 'clocked'"),
    (["gait.max_state_s=0.4"], f"train.init_policy: {POLICY / 'policy.json'}: gait.max_state_s is 0.5, this run's is 0.4"),
])
def test_a_policy_that_does_not_fit_the_run_is_refused(over, message):
    with pytest.raises(ConfigError) as err:
        read_init_policy(finetune(*over))
    assert str(err.value).startswith(message)


def test_the_prior_and_distillation_do_not_go_with_a_started_actor():
    with pytest.raises(ConfigError, match="train.init_policy: the exported policy acts in the plain action space"):
        compose_config(["control=torque", "gait=trot", f"train.init_policy={POLICY}"])
    with pytest.raises(ConfigError) as err:
        compose_config(["train=finetune", "control=torque", "gait=trot", f"train.init_policy={POLICY}",
                        "control.torque_limit.start_fraction=0.5"])
    assert str(err.value).endswith("train.init_policy: the exported policy acts at the full torque limit, so the "
                                   "torque-limit curriculum must be off (control.torque_limit.start_fraction=1)")
    with pytest.raises(ConfigError, match="train.init_policy: .* but train.algorithm is distill"):
        compose_config(["train=distill", "control=torque", "gait=trot", f"train.init_policy={POLICY}",
                        f"train.distill.teachers=[{POLICY}]"])


@pytest.mark.slow
def test_a_policy_that_does_not_fit_is_one_line_and_claims_nothing(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "gait_sweep", "train=finetune", "control=torque", "gait=none",
                           f"train.init_policy={POLICY}", *SMALL, f"hydra.run.dir={run}"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [  # no gait: no gait slot in the observation
        f"config error: train.init_policy: {POLICY / 'policy.json'}: observation gait_reference: 9 wide, this run's is 0"]
    assert not run.exists()
