"""The warp physics backend (MuJoCo Warp on Warp's CPU device) against the mujoco one (C MuJoCo's
mujoco.rollout): the same env, the same start state and actions, the same numbers within float32's reach.

Warp compiles its kernels on first use and caches them under the user's cache directory; the first
run of this module takes about a minute more than later ones.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from gait_sweep.config.checks import ConfigError
from gait_sweep.run.job import config_hash
from gait_sweep.sim.env import GaitEnv

pytest.importorskip("mujoco_warp", reason="the warp backend needs mujoco-warp (pip install -e '.[warp]')")

N = 4
STEPS = 50
# Largest differences measured on these 4 envs over 50 policy steps (docs/warp.md): PD targets qpos
# 5.5e-6, qvel 5.1e-4, energy 5.4e-4 J of 578 J; torque output with the prior qpos 4.8e-5, qvel 2.9e-3
# (rad/s, m/s), energy 5.3e-4 J; rewards below 1e-5. The bounds sit 3-10x above the larger of the two.
TOL = {"qpos": 5e-4, "qvel": 1e-2, "reward": 1e-4, "obs": 1e-2, "energy": 5e-3}


def _pair(compose, overrides: list[str]) -> dict[str, GaitEnv]:
    return {b: GaitEnv(compose(overrides + [f"env.backend={b}", "env.nthread=1"]), N, seed=0)
            for b in ("mujoco", "warp")}


def _run_side_by_side(envs: dict[str, GaitEnv], steps: int, on_step=None) -> dict[str, float]:
    """Step both envs with the same random actions; the largest difference of each quantity seen."""
    gen = torch.Generator().manual_seed(0)
    worst = dict.fromkeys(TOL, 0.0)
    contact_steps = 0
    for i in range(steps):
        if on_step:
            on_step(i)
        a = 0.5 * torch.randn(N, 12, generator=gen)
        out = {}
        for b, env in envs.items():
            obs, rew, done, _ = env.step(a)
            out[b] = {"obs": obs["policy"].numpy(), "reward": rew.numpy(), "done": done.numpy(),
                      **{k: np.array(env.host(getattr(env, k))) for k in ("qpos", "qvel", "contact", "energy")}}
        m, w = out["mujoco"], out["warp"]
        np.testing.assert_array_equal(m["contact"], w["contact"], err_msg=f"contact sets at step {i}")
        np.testing.assert_array_equal(m["done"], w["done"], err_msg=f"episode ends at step {i}")
        contact_steps += int(m["contact"].any())
        for k in TOL:
            worst[k] = max(worst[k], float(np.abs(m[k] - w[k]).max()))
    assert contact_steps > steps // 2, "the robots must stand on the floor for the contact check to mean anything"
    return worst


@pytest.mark.slow
def test_warp_matches_mujoco_over_50_policy_steps(compose):
    """PD targets: positions, velocities, contact sets, rewards, observations and eq. 23 energy."""
    envs = _pair(compose, ["gait=trot"])
    assert envs["warp"].physics.name == "mujoco_warp" and envs["mujoco"].physics.name == "mujoco.rollout"
    worst = _run_side_by_side(envs, STEPS)
    for k, tol in TOL.items():
        assert worst[k] <= tol, f"{k}: warp differs from mujoco by {worst[k]:.2e} > {tol:.0e}"
    assert envs["mujoco"].energy.max() > 1.0  # the energy compared is real work, not zeros


def test_the_warp_env_keeps_its_state_on_the_device(compose, monkeypatch):
    """The warp env's per-env arrays are torch tensors on its device (MuJoCo Warp copies to and from them
    there), and a step without observers converts none of them to a host numpy array; observers still
    get numpy."""
    env = GaitEnv(compose(["gait=trot", "env.backend=warp"]), N, seed=0)
    for name in ("state", "command", "actions", "contact", "energy", "air_time", "gait_match", "sensors"):
        value = getattr(env, name)
        assert isinstance(value, torch.Tensor) and value.device == torch.device("cpu"), name
    assert isinstance(env.gait.index, torch.Tensor) and isinstance(env.gait.table, torch.Tensor)
    env.step(torch.zeros(N, 12))  # warm-up
    to_host = []
    real = torch.Tensor.numpy
    monkeypatch.setattr(torch.Tensor, "numpy", lambda self, *a, **k: to_host.append(tuple(self.shape)) or real(self))
    for _ in range(3):
        obs, rew, done, extras = env.step(torch.zeros(N, 12))
    assert to_host == []  # nothing of the step's state went through numpy
    # logged means stay 0-d tensors on the device (rsl-rl's logger averages them once per iteration)
    assert all(isinstance(v, torch.Tensor) for k, v in extras["log"].items() if k.startswith("Metrics/") and
               k != "Metrics/physics_blowups_total")
    assert isinstance(obs["policy"], torch.Tensor) and obs["policy"].dtype == torch.float32
    monkeypatch.undo()
    seen = []
    env.add_step_hook(seen.append)
    env.step(torch.zeros(N, 12))
    rec = seen[0]
    assert isinstance(rec.qpos, np.ndarray) and isinstance(rec.signals.contact, np.ndarray)
    assert isinstance(rec.rewards["lin_vel"], np.ndarray) and isinstance(rec.physics.joint_torque, np.ndarray)
    np.testing.assert_array_equal(rec.qpos, env.host(env.qpos))
    # an observer that names its envs (the training MCAP logger) gets, and copies, only their rows
    env.remove_step_hook(seen.append)
    env.add_step_hook(seen.append, envs=[2])
    env.step(torch.zeros(N, 12))
    rec = seen[-1]
    assert rec.envs.tolist() == [2] and rec.qpos.shape == (1, env.model.nq) and rec.physics.joint_torque.shape[0] == 1
    np.testing.assert_array_equal(rec.qpos[rec.row(2)], env.host(env.qpos)[2])
    assert rec.signals.contact.shape == (1, 4) and rec.rewards["lin_vel"].shape == (1,)


@pytest.mark.slow
@pytest.mark.parametrize("reference", [[], ["control.prior.swing_flexion=0.5"]], ids=["stance", "gait_motion"])
def test_a_schedule_reaches_the_warp_model(compose, reference):
    """Torque output with the fading PD prior (toward the stance, or the gait's reference motion): the
    training schedule rewrites the actuators' bias on the host model, and the warp backend must take it
    up (a new device model) as mujoco.rollout does."""
    envs = _pair(compose, ["gait=trot", "control=torque", *reference])

    def schedule(i: int) -> None:
        for env in envs.values():
            env.actuation.set_prior_weight(1.0 if i < 25 else 0.25)

    worst = _run_side_by_side(envs, STEPS, on_step=schedule)
    for k, tol in TOL.items():
        assert worst[k] <= tol, f"{k}: warp differs from mujoco by {worst[k]:.2e} > {tol:.0e}"
    # the prior acts: without it the same actions give other states
    plain = GaitEnv(compose(["gait=trot", "control=torque", "env.backend=warp"]), N, seed=0)
    gen = torch.Generator().manual_seed(0)
    for _ in range(10):
        plain.step(0.5 * torch.randn(N, 12, generator=gen))
    ref = GaitEnv(compose(["gait=trot", "control=torque", "env.backend=warp"]), N, seed=0)
    ref.actuation.set_prior_weight(1.0)
    gen = torch.Generator().manual_seed(0)
    for _ in range(10):
        ref.step(0.5 * torch.randn(N, 12, generator=gen))
    assert np.abs(plain.host(plain.qpos) - ref.host(ref.qpos)).max() > 1e-2


def test_a_diverged_warp_world_is_reset_once_and_steps_on(compose):
    """NaN in one world's state: like mujoco.rollout, the world is counted once, reset to the stance
    and steps finitely from the next step on (the device's solver warm start must not keep the NaN)."""
    env = GaitEnv(compose(["gait=trot", "env.backend=warp"]), N, seed=0)
    for _ in range(3):
        env.step(torch.zeros(N, 12))
    env.state[1, env.qvel_slice] = np.nan
    blown = []
    for _ in range(6):
        _, rew, _, _ = env.step(torch.zeros(N, 12))
        blown.append(np.array(env.host(env.blown)))
        assert torch.isfinite(rew).all()
    assert blown[0].tolist() == [False, True, False, False]
    assert not np.any(blown[1:]) and env.blowups_total == 1
    assert np.isfinite(env.host(env.state)).all()


def test_warp_backend_is_refused_where_mujoco_warp_has_no_support(compose):
    with pytest.raises(ConfigError, match=r"env\.solver\.solver: pgs is not in MuJoCo Warp"):
        compose(["env.backend=warp", "env.solver.solver=pgs"])
    with pytest.raises(ConfigError, match=r"env\.backend: one of mujoco, warp, got 'jax'"):
        compose(["env.backend=jax"])
    compose(["env.backend=warp", "env.solver.solver=cg"])  # cg is in MuJoCo Warp


def test_a_model_mujoco_warp_cannot_run_is_refused_with_its_reason(compose):
    """Past the config check (a model built by hand): MuJoCo Warp's own reason, as a config error."""
    from gait_sweep.sim.physics import WarpPhysics
    from gait_sweep.sim.robot import build_model

    cfg = compose(["env.solver.solver=pgs"])  # fine for the mujoco backend
    model = build_model(cfg.robot, cfg.control, cfg.env)
    with pytest.raises(ConfigError, match=r"env\.backend: warp cannot run this model: .*PGS"):
        WarpPhysics(model, 2, cfg.env.decimation, "cpu")


def test_without_mujoco_warp_the_backend_says_what_to_install(compose, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # import fails as if not installed
    with pytest.raises(ConfigError, match=r"env\.backend: warp needs the mujoco-warp package \(pip install"):
        GaitEnv(compose(["env.backend=warp"]), 2)


def test_the_backend_is_hashed_only_when_it_is_not_the_default(compose):
    assert config_hash(compose(["env.backend=mujoco"])) == config_hash(compose([]))
    assert config_hash(compose(["env.backend=warp"])) != config_hash(compose([]))


@pytest.mark.slow
def test_a_tiny_training_runs_end_to_end_on_the_warp_backend(tmp_path):
    """`python -m gait_sweep train=smoke env.backend=warp`: training, selection and evaluation."""
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "gait=trot", "train=smoke", "env.backend=warp",
                        "eval.duration_s=0.3", "eval.select.duration_s=0.2", f"hydra.run.dir={out}"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "it     2/2" in r.stdout
    assert sorted(p.name for p in out.glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]
    results = json.loads((out / "eval.json").read_text())
    assert [c["command"] for c in results["commands"]] == [[3, 0, 0], [2, 0, 0], [1, 0, 0]]
    assert "backend: warp" in (out / ".hydra" / "config.yaml").read_text()


@pytest.mark.slow
def test_bench_compares_the_backends_at_each_n(capsys):
    """`python -m gait_sweep.tools.bench --backend warp`: raw physics, env and training of each backend at each
    N, measured in one run, printed with the ratio warp / mujoco."""
    from gait_sweep.tools import bench

    bench.main(["--backend", "warp", "--backend-envs", "4,8", "--steps", "2", "--iterations", "1", "--threads", "1",
                "train=smoke", "train.num_steps_per_env=4"])
    out = capsys.readouterr().out
    assert out.count("env work outside the physics (warp)") == 2 and out.count("env work outside the physics (mujoco)") == 2
    rows = [line.split() for line in out.splitlines() if line.split()[:1] in (["4"], ["8"]) and "work" not in line]
    assert [(r[0], r[1]) for r in rows] == [(n, part) for n in ("4", "8") for part in ("raw", "env", "train")]
    for _, _, mujoco_rate, warp_rate, ratio in rows:
        assert float(mujoco_rate) > 0 and float(warp_rate) > 0
        # the printed rates are rounded to whole steps/s, the ratio to 2 decimals: the ratio of the rounded
        # rates is off by up to half a unit in each rate's relative terms, plus the ratio's own rounding
        w, m = float(warp_rate), float(mujoco_rate)
        slack = 0.005 + (w / m) * (0.5 / w + 0.5 / m) + 1e-9
        assert ratio.endswith("x") and abs(float(ratio[:-1]) - w / m) <= slack
