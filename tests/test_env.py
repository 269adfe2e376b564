from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from gait_sweep.mdp.geometry import quat_rotate_inverse, quat_to_rpy
from gait_sweep.sim.env import GaitEnv

OBS_DIM = 54  # the paper's 52 + sin, cos of the heading (on in conf/env/flat.yaml), counted by hand


@pytest.fixture(scope="module")
def env():
    from gait_sweep.config import compose_config

    e = GaitEnv(compose_config([]), num_envs=8, seed=3)
    yield e
    e.close()


def test_vecenv_api_shapes_and_dtypes(env):
    obs = env.get_observations()
    assert obs["policy"].shape == (8, OBS_DIM) and obs["policy"].dtype == torch.float32
    assert env.num_actions == 12 and env.max_episode_length == 1000
    obs, rew, done, extras = env.step(torch.zeros(8, 12))
    assert obs["policy"].shape == (8, OBS_DIM)
    assert rew.shape == (8,) and rew.dtype == torch.float32
    assert done.shape == (8,) and done.dtype == torch.long
    assert extras["time_outs"].shape == (8,) and extras["time_outs"].dtype == torch.bool
    assert "Metrics/lin_vel_error" in extras["log"]
    assert env.episode_length_buf.shape == (8,)


def test_observation_layout(env):
    env.set_commands([1.5, 0.0, 0.0])
    obs = env.reset()["policy"].numpy()
    np.testing.assert_allclose(obs[:, 6:9], [[0, 0, -1]] * 8, atol=1e-6)  # projected gravity, upright
    np.testing.assert_allclose(obs[:, 37:40], [[1.5, 0, 0]] * 8)  # command
    np.testing.assert_allclose(obs[:, 40:52], 0.0)  # previous action after reset
    np.testing.assert_allclose(obs[:, 52:54], [[0.0, 1.0]] * 8, atol=1e-6)  # heading: yaw 0 at the start
    assert np.all(np.abs(obs[:, 9:21]) <= env.cfg.env.init_joint_noise + 1e-6)  # joints near stance
    env.fixed_command = None


def test_time_out_is_not_a_termination(compose):
    cfg = compose(["env.episode_length_s=0.1"])  # 5 policy steps
    e = GaitEnv(cfg, num_envs=4, seed=0)
    for _ in range(4):
        _, _, done, extras = e.step(torch.zeros(4, 12))
        assert not done.any()
    _, _, done, extras = e.step(torch.zeros(4, 12))
    assert done.all() and extras["time_outs"].all()
    assert int(e.episode_length_buf.max()) == 0  # all reset, no Python loop needed
    e.close()


def test_aborted_envs_reset_others_untouched(compose):
    cfg = compose([])
    e = GaitEnv(cfg, num_envs=4, seed=0)
    for _ in range(3):
        e.step(torch.zeros(4, 12))
    e.state[1, e.qpos_slice.start + 2] = 0.2  # env 1's base far below the height bound
    x_before = e.qpos[[0, 2, 3], 0].copy()
    _, _, done, extras = e.step(torch.zeros(4, 12))
    assert done.tolist() == [0, 1, 0, 0] and not extras["time_outs"][1]
    assert extras["log"]["Episode_Termination/height"] == 1.0
    assert e.episode_length_buf.tolist() == [4, 0, 4, 4]
    assert e.qpos[1, 2] == pytest.approx(cfg.robot.standing_pose.base_height)
    assert np.all(np.abs(e.qpos[[0, 2, 3], 0] - x_before) < 0.05)
    e.close()


def test_same_seed_same_rollout(compose):
    cfg = compose([])

    def run(seed):
        e = GaitEnv(cfg, num_envs=6, seed=seed)
        g = torch.Generator().manual_seed(0)
        out = []
        for _ in range(10):
            obs, rew, _, _ = e.step(0.5 * torch.randn(6, 12, generator=g))
            out.append((obs["policy"].clone(), rew.clone()))
        e.close()
        return out

    a, b, c = run(1), run(1), run(2)
    for (oa, ra), (ob, rb) in zip(a, b):
        assert torch.equal(oa, ob) and torch.equal(ra, rb)
    assert not torch.equal(a[0][0], c[0][0])


def test_commands_cover_configured_range(compose):
    e = GaitEnv(compose([]), num_envs=512, seed=0)
    vx = e.command[:, 0]
    assert vx.min() >= 0.0 and vx.max() <= 3.0 and vx.max() > 2.8 and vx.min() < 0.2
    e.close()


def test_torque_mode_applies_scaled_clipped_torques(compose):
    cfg = compose(["control=torque"])
    e = GaitEnv(cfg, num_envs=2, seed=0)
    a = torch.zeros(2, 12)
    a[0, 0] = 1.0
    a[1, 0] = 100.0  # clipped at the 80 N m peak
    e.step(a)
    tau = e.last_record.signals.joint_torque
    assert tau[0, 0] == pytest.approx(cfg.control.action_scale)
    assert tau[1, 0] == pytest.approx(cfg.robot.actuators.peak_torque)
    e.close()


def test_quaternion_helpers():
    yaw = 0.7
    q = np.array([[np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]])
    v = quat_rotate_inverse(q, np.array([[1.0, 0.0, 0.0]]))
    np.testing.assert_allclose(v, [[np.cos(yaw), -np.sin(yaw), 0]], atol=1e-12)
    r, p, y = quat_to_rpy(q)
    assert y[0] == pytest.approx(yaw) and r[0] == pytest.approx(0) and p[0] == pytest.approx(0)


@pytest.mark.slow
def test_a_physics_blowup_is_reset_counted_and_training_goes_on(tmp_path):
    """NaN injected into some worlds: those envs end their episode with a zero reward and come back
    at the stance, nothing non-finite reaches PPO, the count is logged, and training completes."""
    import math

    from gait_sweep.config import compose_config
    from gait_sweep.run.train import make_runner

    cfg = compose_config(["train=smoke"])
    runner, env = make_runner(cfg, tmp_path)
    step = env.physics_step
    calls = {"n": 0}

    def unstable(ctrl):
        calls["n"] += 1
        if calls["n"] % 3 == 0:
            env.state[calls["n"] % env.num_envs, env.qvel_slice] = np.nan  # diverges in this step
        step(ctrl)

    env.physics_step = unstable
    obs, rew, done, extras = None, None, None, None
    for _ in range(3):
        obs, rew, done, extras = env.step(torch.zeros(env.num_envs, 12))
    k = 3 % env.num_envs
    assert bool(done[k]) and float(rew[k]) == 0.0 and env.last_record.aborts["physics_blowup"][k]
    assert torch.isfinite(obs["policy"]).all() and torch.isfinite(rew).all()
    assert extras["log"]["Metrics/physics_blowups_total"] == 1.0 and env.episode_length_buf[k] == 0
    runner.learn(cfg.train.max_iterations)
    assert env.blowups_total == calls["n"] // 3
    for p in runner.alg.actor.parameters():
        assert torch.isfinite(p).all()
    env.close()
    assert math.isfinite(env.energy.sum())


def test_torque_feedforward_is_the_stance_holding_torque(compose):
    """control.feedforward=stance: a zero action commands the torques a PD stand settles to; the
    legs mirror left/right (HAA opposite, HFE and KFE equal) and the hips carry the weight."""
    cfg = compose(["control=torque", "control.feedforward=stance", "env.nthread=1"])
    env = GaitEnv(cfg, 2)
    ff = env.actuation.torque_feedforward.reshape(4, 3)  # LF RF LH RH x HAA HFE KFE
    np.testing.assert_allclose(env.actuation.ctrl(np.zeros((2, 12))), np.tile(ff.ravel(), (2, 1)))
    np.testing.assert_allclose(ff[0, 1:], ff[1, 1:], rtol=0.05)  # LF vs RF
    np.testing.assert_allclose(ff[0, 0], -ff[1, 0], rtol=0.05, atol=0.2)
    assert np.all(np.abs(ff[:, 1]) > 5.0)  # HFE torques hold a 45 kg body
    env.close()
    plain = GaitEnv(compose(["control=pd", "control.feedforward=stance", "env.nthread=1"]), 1)
    assert not plain.actuation.torque_feedforward.any()  # PD targets already hold the stance
    plain.close()


def test_heading_slot_is_sin_cos_of_yaw_since_the_start(compose):
    cfg = compose(["env.observe_heading=true"])
    e = GaitEnv(cfg, num_envs=3, seed=0)
    obs = e.reset()["policy"].numpy()
    assert obs.shape == (3, OBS_DIM)
    from gait_sweep.sim.observations import layout

    heading = layout(cfg)["heading"]
    assert heading == slice(52, 54)
    np.testing.assert_allclose(obs[:, heading], [[0.0, 1.0]] * 3, atol=1e-6)  # every episode starts at yaw 0
    yaw = np.array([0.3, -1.2, 2.5])
    e.qpos[:, 3:7] = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], axis=1)
    np.testing.assert_allclose(e.heading(), np.stack([np.sin(yaw), np.cos(yaw)], axis=1), atol=1e-12)
    e.close()
    off = GaitEnv(compose(["env.observe_heading=false"]), num_envs=2, seed=0)
    assert off.heading().shape == (2, 0) and off.obs_dim == OBS_DIM - 2
    off.close()


def test_yaw_sin_cos_equals_the_yaw_of_quat_to_rpy_under_roll_and_pitch():
    from gait_sweep.mdp.geometry import yaw_sin_cos

    rng = np.random.default_rng(0)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    yaw = quat_to_rpy(q)[2]
    np.testing.assert_allclose(yaw_sin_cos(q), np.stack([np.sin(yaw), np.cos(yaw)], axis=1), atol=1e-12)


@pytest.mark.parametrize("overrides, width", [([], 54), (["gait=trot"], 63), (["env.observe_heading=false"], 52),
                                              (["gait=pace", "gait.mode=clocked", "gait.period_s=0.4"], 64),
                                              (["gait=all"], 63),
                                              (["gait=all", "env.gait_slots=[trot,pace,none]"], 66)])
def test_the_observation_is_its_table_of_terms(compose, overrides, width):
    """The env's observation is the concatenation of gait_sweep.sim.observations' terms: its width is the
    table's size (counted by hand here: 52 + 2 heading + 9 free or 10 clocked gait slot), and every
    term's columns hold that term's function of the env, after reset and after a step."""
    from gait_sweep.sim.observations import OBS_TERMS, layout, size

    cfg = compose(overrides)
    e = GaitEnv(cfg, num_envs=3, seed=1)
    assert size(cfg) == width == e.obs_dim
    cols = layout(cfg)
    assert [cols[t.name].start for t in OBS_TERMS][1:] == [cols[t.name].stop for t in OBS_TERMS][:-1]
    for k in range(2):
        obs = e.step(torch.full((3, 12), 0.3))[0] if k else e.get_observations()
        for t in OBS_TERMS:
            np.testing.assert_array_equal(obs["policy"][:, cols[t.name]].numpy(),
                                          np.asarray(t.fn(e), dtype=np.float32), err_msg=t.name)
    e.close()


def test_the_gait_slot_is_each_envs_gait_one_hot_and_zeros_for_a_gait_without_one(compose):
    cfg = compose(["gait=all", "gait.gaits=[trot,pace,half_bound]", "env.gait_slots=[pace,trot]"])
    e = GaitEnv(cfg, num_envs=4, seed=0)
    e.set_gaits(np.array([0, 1, 2, 1]))  # trot, pace, half bound (no slot), pace
    np.testing.assert_array_equal(e.gait_slot(), [[0, 1], [1, 0], [0, 0], [1, 0]])
    e.step(torch.zeros(4, 12))
    from gait_sweep.sim.observations import layout

    assert layout(cfg)["gait_slot"] == slice(63, 65)  # the observation's last columns
    np.testing.assert_array_equal(e.get_observations()["policy"][:, 63:].numpy(), e.gait_slot())
    e.close()


@pytest.mark.parametrize("slots, message", [
    ("[trot,trot]", "env.gait_slots[1]: a gait name given once, got 'trot'"),
    ("[trot,gallop]", "env.gait_slots[1]: 'gallop' is not a gait this run trains (trot, pace)")])
def test_a_gait_slot_named_twice_or_of_no_gait_of_the_run_is_refused_with_the_field(compose, slots, message):
    from gait_sweep.config import ConfigError

    with pytest.raises(ConfigError, match=re.escape(f"command-line override env.gait_slots={slots}: {message}")):
        compose(["gait=all", "gait.gaits=[trot,pace]", f"env.gait_slots={slots}"])


def test_the_memory_estimate_counts_the_configs_observation(compose):
    from gait_sweep.run.resources import memory_estimate_bytes

    base = compose(["train.num_envs=10", "train.num_steps_per_env=5"])
    wide = compose(["train.num_envs=10", "train.num_steps_per_env=5", "gait=trot"])
    # rollout storage holds actor and critic observations, float32, per env and step: 9 more values each
    assert memory_estimate_bytes(wide) - memory_estimate_bytes(base) == 10 * 5 * 2 * 9 * 4


def test_the_reward_reads_the_trackers_time_in_state_as_a_copy(compose):
    e = GaitEnv(compose(["gait=rotary_gallop"]), num_envs=4, seed=0)
    for _ in range(3):
        e.step(torch.zeros(4, 12))
    held = e.last_record.signals.gait_state_time
    np.testing.assert_array_equal(held, e.gait.time_in_state)
    assert held.max() > 0.0  # a standing robot holds some set for more than one step
    e.state[1, e.qpos_slice.start + 2] = 0.2  # env 1 aborts in this step; its reset zeroes the tracker in place
    _, _, done, _ = e.step(torch.zeros(4, 12))
    assert done[1] and e.gait.time_in_state[1] == 0.0
    assert e.last_record.signals.gait_state_time[1] > 0.0  # the step's reward inputs kept the time it was paid on
    e.close()
    e = GaitEnv(compose(["gait=none"]), num_envs=2, seed=0)
    e.step(torch.zeros(2, 12))
    np.testing.assert_array_equal(e.last_record.signals.gait_state_time, 0.0)
    e.close()
