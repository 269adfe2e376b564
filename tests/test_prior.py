"""The fading PD prior under a torque policy: its schedule, its checks, its physics, and that a
torque checkpoint is evaluated as pure torque."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from conftest import named_source

from gait_sweep.config import STUDIES_SEARCHPATH as SEARCHPATH
from gait_sweep.config import ConfigError, PriorConfig, TorqueLimitConfig
from gait_sweep.sim.env import GaitEnv

PRIOR = ["control=torque", "control.prior.kp=80.0", "control.prior.kd=2.0"]


def test_beta_schedule_start_middle_and_exactly_zero_after_the_end():
    exp = PriorConfig(kp=80.0, kd=2.0, schedule="exponential", half_life_iterations=50.0, end_iteration=300)
    assert exp.beta(0) == 1.0
    assert exp.beta(50) == pytest.approx(0.5) and exp.beta(100) == pytest.approx(0.25)
    assert exp.beta(299) > 0.0
    assert exp.beta(300) == 0.0 and exp.beta(301) == 0.0 and exp.beta(10_000) == 0.0
    lin = PriorConfig(kp=80.0, schedule="linear", end_iteration=200)
    assert lin.beta(0) == 1.0 and lin.beta(100) == pytest.approx(0.5) and lin.beta(199) == pytest.approx(0.005)
    assert lin.beta(200) == 0.0
    assert PriorConfig().beta(0) == 0.0  # kp = kd = 0: no prior


@pytest.mark.parametrize("overrides, file, message", [
    (PRIOR + ["control.prior.end_iteration=650"], "control/torque.yaml",
     "control.prior.end_iteration: 650 must be below train.max_iterations (650)"),
    (PRIOR + ["control.prior.schedule=cosine"], "control/torque.yaml", "control.prior.schedule:"),
    (PRIOR + ["control.prior.half_life_iterations=0"], "control/torque.yaml",
     "control.prior.half_life_iterations: must be > 0"),
    (["control=torque", "control.prior.kp=-1.0"], "control/torque.yaml", "control.prior.kp: must be >= 0"),
    (["control=pd", "control.prior.kp=80.0"], "control/pd.yaml", "control.prior: a PD prior is for torque"),
    (["control=torque", "train=smoke"], "control/torque.yaml",  # the default prior outlasts a smoke run
     "control.prior.end_iteration: 300 must be below train.max_iterations (2)"),
    (PRIOR + ["control.prior.swing_flexion=-0.5"], "control/torque.yaml", "control.prior.swing_flexion: must be >= 0"),
    (PRIOR + ["gait=none", "control.prior.swing_flexion=0.5"], "control/torque.yaml",
     "control.prior.swing_flexion: 0.5 makes the fading prior follow the gait, but gait none has no reference"),
    (["control=torque", "gait=trot", "control.prior.kp=0", "control.prior.kd=0", "control.prior.swing_flexion=0.5"],
     "control/torque.yaml", "control.prior.swing_flexion: 0.5 makes the fading prior follow the gait, but the prior is off"),
])
def test_prior_settings_are_checked_and_name_the_file(compose, overrides, file, message):
    with pytest.raises(ConfigError) as err:
        compose(overrides)
    assert named_source(overrides, file, message) in str(err.value) and message in str(err.value)


def test_the_torque_default_fades_the_pd_gains_out_before_the_default_budget_ends(compose):
    cfg = compose(["control=torque"])
    pd = compose(["control=pd"]).control
    prior = cfg.control.prior
    assert prior.enabled and (prior.kp, prior.kd) == (pd.kp, pd.kd)
    assert prior.beta(0) == 1.0 and prior.beta(prior.end_iteration - 1) > 0.0
    assert prior.end_iteration < cfg.train.max_iterations and prior.beta(cfg.train.max_iterations - 1) == 0.0


@pytest.mark.slow
def test_torque_output_trains_with_the_sharper_tracking_kernel_unless_a_reward_is_named(compose):
    """control=torque picks reward=tuned_torque: reward=tuned with c_v2 sharper and the gait-error factor
    on, nothing else; a reward named on the command line wins, and the torque study's base keeps
    reward=tuned so its rows keep their meaning."""
    torque, pd = compose(["control=torque"]).reward, compose([]).reward
    assert torque.name == "tuned_torque" and pd.name == "tuned"
    assert torque.constants.c_v2 == -8.0 and pd.constants.c_v2 == -5.0
    assert torque.weights == pd.weights
    k = torque.constants
    assert (k.gait_error_sigma, k.gait_error_form) == (0.25, "transition")
    assert dataclasses.replace(k, c_v2=pd.constants.c_v2, gait_error_sigma=pd.constants.gait_error_sigma,
                               gait_error_form=pd.constants.gait_error_form) == pd.constants
    assert compose(["control=torque", "reward=tuned"]).reward == pd
    assert compose(["control=torque", "reward=paper"]).reward.name == "paper"
    assert compose([SEARCHPATH, "+experiment=torque_study"]).reward.name == "tuned"


def _substep_torques(env: GaitEnv, action: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """One policy step; the (N, decimation, 12) torques applied and joint positions reached."""
    env.step(torch.full((env.num_envs, 12), action))
    sens = env.physics_record()
    return sens.joint_torque, sens.joint_position


def test_prior_adds_pd_feedback_and_vanishes_at_zero_weight(compose):
    env = GaitEnv(compose(PRIOR + ["env.decimation=4", "env.timestep=0.005"]), num_envs=2, seed=0)
    env.actuation.set_prior_weight(1.0)
    tau, q = _substep_torques(env)
    # with the prior on, the torque follows q within the policy step (PD at the physics rate)
    assert np.ptp(tau, axis=1).max() > 0.1
    expected = 80.0 * (env.stance_joints - q[:, :-1]) - 2.0 * env.physics_record().joint_velocity[:, :-1]
    np.testing.assert_allclose(tau[:, 1:], np.clip(expected, -80, 80), atol=1e-6)
    env.actuation.set_prior_weight(0.0)
    tau, q = _substep_torques(env, action=0.1)
    np.testing.assert_allclose(tau, 20.0 * 0.1, atol=1e-12)  # pure torque: constant, the policy's alone
    assert np.ptp(q, axis=1).max() > 1e-4  # while the joints move
    env.close()


def test_the_swing_offset_lifts_each_foot_from_the_stance_in_its_knees_bend(compose):
    import mujoco

    from gait_sweep.sim.actuation import swing_offset
    from gait_sweep.sim.robot import build_model, foot_name, stance_qpos

    cfg = compose(["control=torque"])
    q = stance_qpos(cfg.robot)
    offset = swing_offset(q[7:], 0.5).reshape(4, 3)
    assert offset[:2].tolist() == [[0.0, 0.25, -0.5]] * 2 and offset[2:].tolist() == [[0.0, -0.25, 0.5]] * 2
    model = build_model(cfg.robot, cfg.control, cfg.env)
    data = mujoco.MjData(model)
    feet = [model.geom(foot_name(leg)).id for leg in ("LF", "RF", "LH", "RH")]

    def foot_heights(qpos):
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        return data.geom_xpos[feet].copy()

    lifted = q.copy()
    lifted[7:] += offset.reshape(12)
    rise = foot_heights(lifted) - foot_heights(q)
    assert np.all((0.08 < rise[:, 2]) & (rise[:, 2] < 0.10))  # the docstring's 0.09 m at 0.5 rad
    assert np.all(np.abs(rise[:, 0]) < 0.03)  # the foot stays under its hip


def test_the_prior_follows_the_gaits_reference_motion(compose):
    from gait_sweep.sim.actuation import swing_offset

    # trot at a 0.2 s period: the reference changes state every 0.1 s (5 policy steps)
    cfg = compose(PRIOR + ["gait=trot", "gait.period_s=0.2", "control.prior.swing_flexion=0.5"])
    env = GaitEnv(cfg, num_envs=2, seed=0)
    env.actuation.set_prior_weight(1.0)
    first = env.gait.reference().copy()
    assert first.tolist() == [[True, False, False, True]] * 2  # the sequence's first set: LF and RH down
    ctrl = env.actuation.ctrl(np.full((2, 12), 0.1), ~first)
    lifted = env.stance_joints + np.repeat(~first, 3, axis=1) * swing_offset(env.stance_joints, 0.5)
    np.testing.assert_allclose(ctrl, 80.0 * lifted + 20.0 * 0.1)  # the PD's constant part aims at the motion
    for _ in range(5):
        env.step(torch.zeros(2, 12))
    assert env.gait.reference().tolist() == [[False, True, True, False]] * 2  # on the clock, whatever the feet
    heights, matched = [], 0.0
    for _ in range(40):  # four strides under the prior alone: each diagonal pair lifts in its turn
        up = ~env.gait.reference()
        env.step(torch.zeros(2, 12))
        z = env.last_record.foot_position[:, :, 2]
        heights.append((z * up).sum(1) / 2 - (z * ~up).sum(1) / 2)
        matched += env.gait_match.mean() / 40
    assert np.mean(heights) > 0.015  # the reference's swing feet ride above its stance feet
    assert matched > 0.5  # so a policy of zeros trots (0.7 here; under the stance prior it stands: 0)
    env.actuation.set_prior_weight(0.0)
    assert not env.actuation.follows_gait  # evaluation (beta 0): pure torque, no reference
    env.close()


def test_the_prior_probe_tabulates_what_the_prior_runs_alone(tmp_path, capsys):
    import pandas as pd

    from studies.prior_probe import main

    assert main(["--gaits", "trot", "--flexion", "0,0.6", "--period", "0.5", "--steps", "40", "--envs", "2",
                 "--out", str(tmp_path)]) == 0
    table = pd.read_csv(tmp_path / "prior_probe.csv")
    stance, motion = table.itertuples(index=False)
    assert (stance.swing_flexion, motion.swing_flexion) == (0.0, 0.6)
    assert stance.gait_match < 0.05 < 0.3 < motion.gait_match  # the stance prior stands; the motion trots
    assert abs(stance.swing_lift_m) < 0.005 < 0.02 < motion.swing_lift_m
    assert "| trot | 0.6 | 0.5 |" in (tmp_path / "prior_probe.md").read_text() and "| trot | 0.6" in capsys.readouterr().out
    with pytest.raises(ConfigError, match="gait nosuch with overrides \\[\\]: In 'config': Could not find 'gait/nosuch'"):
        main(["--gaits", "nosuch", "--steps", "1"])
    with pytest.raises(ConfigError, match="control.prior: the probe runs the fading prior"):
        main(["--gaits", "trot", "--flexion", "0", "--steps", "1", "control.prior.kp=0", "control.prior.kd=0"])


@pytest.mark.slow
def test_training_with_the_prior_logs_beta_and_evaluation_runs_pure_torque(compose, tmp_path, monkeypatch):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.rundir import last_checkpoint
    from gait_sweep.run.train import train

    cfg = compose(PRIOR + ["train=smoke", "train.max_iterations=4", "control.prior.end_iteration=2",
                           "control.prior.schedule=linear", "train.log_envs=0"])
    train(cfg, tmp_path)
    ea = EventAccumulator(str(tmp_path))
    ea.Reload()
    beta = [e.value for e in ea.Scalars("Control/prior_weight")]
    assert beta == pytest.approx([1.0, 0.5, 0.0, 0.0])
    seen = []
    orig = GaitEnv.step

    def spy(self, actions):
        out = orig(self, actions)
        rec = self.physics_record()
        seen.append((self.actuation.prior_weight, np.ptp(rec.joint_torque, axis=1).max(),
                     np.ptp(rec.joint_position, axis=1).max()))
        return out

    monkeypatch.setattr(GaitEnv, "step", spy)
    evaluate_checkpoint(cfg, last_checkpoint(tmp_path), duration_s=0.2)
    assert seen and all(w == 0.0 for w, _, _ in seen)
    assert all(dtau == 0.0 for _, dtau, _ in seen)  # held constant over each policy step...
    assert max(dq for _, _, dq in seen) > 1e-4  # ...while q changes


# ----------------------------------------------------------------------- torque-limit curriculum
# the limit alone (the default prior off): prior rows add PRIOR[1:]
LIMIT = ["control=torque", "control.torque_limit.start_fraction=0.3", "control.torque_limit.end_iteration=2",
         "control.prior.kp=0.0", "control.prior.kd=0.0"]


def test_torque_limit_grows_linearly_to_the_peak_and_stays_there():
    lim = TorqueLimitConfig(start_fraction=0.3, end_iteration=100)
    assert lim.fraction(0) == pytest.approx(0.3) and lim.fraction(50) == pytest.approx(0.65)
    assert lim.fraction(99) < 1.0 and lim.fraction(100) == 1.0 and lim.fraction(10_000) == 1.0
    assert TorqueLimitConfig().fraction(0) == 1.0 and not TorqueLimitConfig().enabled


@pytest.mark.parametrize("overrides, file, message", [
    (["control=torque", "control.torque_limit.start_fraction=0"], "control/torque.yaml",
     "control.torque_limit.start_fraction: must be in (0, 1]"),
    (["control=torque", "control.torque_limit.start_fraction=1.5"], "control/torque.yaml",
     "control.torque_limit.start_fraction: must be in (0, 1]"),
    (LIMIT[:2] + ["control.torque_limit.end_iteration=0"], "control/torque.yaml",
     "control.torque_limit.end_iteration: must be >= 1"),
    (LIMIT[:2] + ["control.torque_limit.end_iteration=650"], "control/torque.yaml",
     "control.torque_limit.end_iteration: 650 must be below train.max_iterations (650)"),
    (["control=pd", "control.torque_limit.start_fraction=0.5"], "control/pd.yaml",
     "control.torque_limit: a torque-limit curriculum is for torque output"),
])
def test_torque_limit_settings_are_checked_and_name_the_file(compose, overrides, file, message):
    with pytest.raises(ConfigError) as err:
        compose(overrides)
    assert named_source(overrides, file, message) in str(err.value) and message in str(err.value)


@pytest.mark.parametrize("with_prior", [False, True])
def test_the_limit_clips_the_applied_torque(compose, with_prior):
    extra = PRIOR[1:] if with_prior else []
    env = GaitEnv(compose(LIMIT + extra), num_envs=2, seed=0)
    if with_prior:
        env.actuation.set_prior_weight(1.0)
    env.actuation.set_torque_limit_fraction(0.3)
    tau, _ = _substep_torques(env, action=4.0)  # asks for 80 N m
    assert np.abs(tau).max() == pytest.approx(24.0)
    env.actuation.set_torque_limit_fraction(1.0)
    if with_prior:
        env.actuation.set_prior_weight(0.0)
    tau, _ = _substep_torques(env, action=2.0)
    np.testing.assert_allclose(tau, 40.0, atol=1e-9)
    env.close()


@pytest.mark.slow
def test_training_with_the_limit_logs_it_and_evaluation_has_the_peak(compose, tmp_path, monkeypatch):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.rundir import last_checkpoint
    from gait_sweep.run.train import train

    cfg = compose(LIMIT + ["train=smoke", "train.max_iterations=3", "train.log_envs=0"])
    train(cfg, tmp_path)
    ea = EventAccumulator(str(tmp_path))
    ea.Reload()
    assert [e.value for e in ea.Scalars("Control/torque_limit")] == pytest.approx([24.0, 52.0, 80.0])
    limits = []
    orig = GaitEnv.step

    def spy(self, actions):
        limits.append((self.actuation.torque_limit, float(self.model.actuator_forcerange[:, 1].min())))
        return orig(self, actions)

    monkeypatch.setattr(GaitEnv, "step", spy)
    evaluate_checkpoint(cfg, last_checkpoint(tmp_path), duration_s=0.1)
    assert limits and all(lim == (80.0, 80.0) for lim in limits)
