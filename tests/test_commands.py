"""Training commands: level sampling, the speed curriculum's update rule, and the env's use of both."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from gait_sweep.config import CommandConfig, CurriculumConfig, RewardConfig
from gait_sweep.mdp.rewards import lin_vel_best
from gait_sweep.sim.commands import CommandSampler, promote
from gait_sweep.sim.env import GaitEnv


def curriculum(**kw) -> CommandConfig:
    return CommandConfig(vx=[0.0, 3.0], curriculum=CurriculumConfig(enabled=True, **kw))


def test_promote_grows_only_above_threshold_and_stops_at_the_top():
    cfg = curriculum(start_max=1.0, step=0.5, threshold=0.8)
    assert promote(1.0, 0.79, cfg) == 1.0
    assert promote(1.0, 0.80, cfg) == 1.0  # strictly above
    assert promote(1.0, 0.81, cfg) == 1.5
    assert promote(2.8, 0.95, cfg) == 3.0  # capped at env.command.vx's top
    assert promote(3.0, 1.0, cfg) == 3.0


def test_a_gait_threshold_holds_the_range_until_the_gait_is_matched():
    cfg = curriculum(start_max=1.0, step=0.5, threshold=0.8, gait_threshold=0.6)
    assert promote(1.0, 0.9, cfg, gait_match=0.59) == 1.0  # tracked, but off the gait
    assert promote(1.0, 0.9, cfg, gait_match=0.60) == 1.5  # at least the threshold
    assert promote(1.0, 0.7, cfg, gait_match=1.0) == 1.0  # on the gait, not tracked
    sampler = CommandSampler(cfg, window_steps=2)
    sampler.record(np.array([0.9, 0.9]), np.array([0.9, 0.2]))
    sampler.record(np.array([]), np.array([]))  # window mean match 0.55
    assert sampler.vx_max == 1.0 and sampler.judged == pytest.approx((0.9, 0.55))
    sampler.record(np.array([0.9]), np.array([0.7]))
    sampler.record(np.array([0.95]), np.array([0.6]))  # 0.65
    assert sampler.vx_max == 1.5
    plain = CommandSampler(curriculum(start_max=1.0, step=0.5, threshold=0.8))
    plain.record(np.array([0.9]), np.array([0.0]))  # threshold 0: the gait is not judged
    assert plain.vx_max == 1.5


def _judged_env(compose, gait: str) -> GaitEnv:
    """4 envs of 0.2 s episodes under a curriculum that judges the gait (gait_threshold 0.5)."""
    cfg = compose([f"gait={gait}", "env.episode_length_s=0.2", "env.command.vx=[0.0,3.0]",
                   "env.command.vx_levels=[0.0,2.0]", "env.command.curriculum.enabled=true",
                   "env.command.curriculum.start_max=0.5", "env.command.curriculum.threshold=0.5",
                   "env.command.curriculum.gait_threshold=0.5"])
    return GaitEnv(cfg, num_envs=4, seed=0)


def test_the_env_judges_each_ended_episode_by_its_share_of_steps_on_the_gait(compose):
    env = _judged_env(compose, "trot")
    on_gait = np.zeros(4)
    for _ in range(9):
        env.step(torch.zeros(4, 12))
        on_gait += env.gait_match
    assert env.gait.episode_match().tolist() == pytest.approx(on_gait / 9) and env.gait.steps.tolist() == [9] * 4
    # a robot that stands is on a trot's two-foot set for a few steps at most, so it is not promoted
    assert on_gait.max() < 4
    env.step(torch.zeros(4, 12))
    on_gait += env.gait_match  # the episodes' last step (the tracker is reset, this step's match kept)
    assert env.commands.vx_max == 0.5  # the same episodes promote without gait_threshold (test above)
    _, _, _, extras = env.step(torch.zeros(4, 12))
    assert extras["log"]["Curriculum/gait_match"] == pytest.approx(np.mean(on_gait / 10))
    assert 0.5 < extras["log"]["Curriculum/tracking_ratio"] <= 1.0
    env.gait.matched[:] = 1  # the tracker counts per env and resets with the episode
    env.gait.reset(np.array([0, 1]))
    assert env.gait.matched.tolist() == [0, 0, 1, 1]
    env.close()


def test_an_env_without_a_reference_gait_is_promoted_on_its_tracking_alone(compose):
    # the torque default's curriculum judges the gait; gait=none has none to judge, so it must still grow
    env = _judged_env(compose, "none")
    for _ in range(10):
        env.step(torch.zeros(4, 12))
    assert env.gait.episode_match().tolist() == [0.0] * 4  # nothing is ever on a reference that is not there
    assert env.commands.judged[1] == 1.0 and env.commands.vx_max == 1.0
    env.close()


def test_a_gait_threshold_needs_the_curriculum(compose):
    from gait_sweep.config import ConfigError

    with pytest.raises(ConfigError, match="env.command.curriculum.gait_threshold: 0.5 judges .* the curriculum is off"):
        compose(["gait=trot", "env.command.curriculum.gait_threshold=0.5"])
    with pytest.raises(ConfigError, match=r"env.command.curriculum.gait_threshold: must be in \[0, 1\]"):
        CurriculumConfig(gait_threshold=1.5)
    assert compose(["gait=all", "env.command.curriculum.enabled=true",
                    "env.command.curriculum.gait_threshold=0.5"]).env.command.curriculum.gait_threshold == 0.5


def test_promote_without_curriculum_is_the_identity():
    assert promote(3.0, 1.0, CommandConfig()) == 3.0


def test_uniform_sampling_respects_the_curriculum_top():
    sampler = CommandSampler(curriculum(start_max=1.0))
    rng = np.random.default_rng(0)
    vx = sampler.sample(rng, 4000)[:, 0]
    assert vx.min() >= 0.0 and vx.max() <= 1.0 and vx.max() > 0.95
    sampler.record(np.array([0.9]))
    assert sampler.vx_max == 1.5
    assert sampler.sample(rng, 4000)[:, 0].max() > 1.4


def test_levels_are_the_only_values_drawn_and_obey_the_curriculum():
    rng = np.random.default_rng(1)
    vx = CommandSampler(CommandConfig(vx_levels=[0.0, 1.0, 2.0, 3.0])).sample(rng, 2000)[:, 0]
    assert set(np.unique(vx)) == {0.0, 1.0, 2.0, 3.0}
    cfg = CommandConfig(vx_levels=[0.0, 1.0, 2.0, 3.0], curriculum=CurriculumConfig(enabled=True, start_max=1.0))
    sampler = CommandSampler(cfg)
    assert set(np.unique(sampler.sample(rng, 500)[:, 0])) == {0.0, 1.0}
    sampler.record(np.array([0.99]))
    sampler.record(np.array([0.99]))
    assert set(np.unique(sampler.sample(rng, 500)[:, 0])) == {0.0, 1.0, 2.0}


def test_record_promotes_at_most_once_per_window_on_the_windows_mean():
    sampler = CommandSampler(curriculum(start_max=1.0, step=0.5, threshold=0.8), window_steps=4)
    for _ in range(3):
        sampler.record(np.array([0.95, 0.9]))  # good episodes, but the window is not over
    assert sampler.vx_max == 1.0
    sampler.record(np.array([]))  # the window's 4th step: mean 0.925 > 0.8
    assert sampler.vx_max == 1.5
    for ratios in ([0.9], [0.1, 0.2], [], [0.5]):  # mean 0.425: no promotion
        sampler.record(np.array(ratios))
    assert sampler.vx_max == 1.5
    for _ in range(4):  # a window without ended episodes decides nothing
        sampler.record(np.array([]))
    assert sampler.vx_max == 1.5


def test_lin_vel_best_is_the_term_at_zero_error():
    cfg = RewardConfig()
    assert lin_vel_best(cfg, 0.02) == pytest.approx(130 * -10 * 0.02 * -0.25)
    cfg.scale = 0.1
    assert lin_vel_best(cfg, 0.02) == pytest.approx(0.1 * 130 * -10 * 0.02 * -0.25)


def test_env_promotes_after_well_tracked_full_episodes(compose):
    # start_max 0.5 leaves only the level 0: a standing command is tracked nearly perfectly by a
    # standing robot, so the full-length episodes earn most of the best lin_vel sum and it must promote
    cfg = compose(["env.episode_length_s=0.2", "env.command.vx=[0.0,3.0]", "env.command.vx_levels=[0.0,2.0]",
                   "env.command.curriculum.enabled=true", "env.command.curriculum.start_max=0.5",
                   "env.command.curriculum.threshold=0.5"])
    env = GaitEnv(cfg, num_envs=4, seed=0)
    assert env.commands.vx_max == 0.5 and np.all(env.command[:, 0] == 0.0)
    log = {}
    for _ in range(10):  # one full 10-step episode
        _, _, _, extras = env.step(torch.zeros(4, 12))
        log = extras["log"]
    assert env.commands.vx_max == 1.0
    assert log["Curriculum/vx_max"] == 1.0
    env.close()


def test_evaluation_commands_never_move_the_curriculum(compose):
    cfg = compose(["env.episode_length_s=0.2", "env.command.curriculum.enabled=true",
                   "env.command.curriculum.threshold=0.1"])
    env = GaitEnv(cfg, num_envs=2, seed=0)
    env.set_commands([0.0, 0.0, 0.0])
    for _ in range(10):
        env.step(torch.zeros(2, 12))
    assert env.commands.vx_max == 1.0
    env.close()


def test_interval_steps_lie_in_the_range_and_are_at_least_one_step():
    sampler = CommandSampler(CommandConfig(resample_s=[0.1, 0.3]))
    steps = sampler.interval_steps(np.random.default_rng(0), 1000, 0.02)
    assert sampler.resamples and steps.min() == 5 and steps.max() == 15
    short = CommandSampler(CommandConfig(resample_s=[0.001, 0.001]))
    assert np.all(short.interval_steps(np.random.default_rng(0), 10, 0.02) == 1)
    assert not CommandSampler(CommandConfig()).resamples


def _commands_over(env, steps: int) -> np.ndarray:
    seen = [env.command.copy()]
    for _ in range(steps):
        env.step(torch.zeros(env.num_envs, 12))
        seen.append(env.command.copy())
    return np.stack(seen)  # (steps + 1, N, 3)


def test_commands_change_within_the_episode_exactly_when_each_countdown_runs_out(compose):
    # a 0.1 s interval is 5 policy steps; a 1 s episode is 50, so every env redraws at steps 5, 10, ...
    cfg = compose(["env.episode_length_s=1.0", "env.command.resample_s=[0.1,0.1]", "constraints.grace_steps=1000"])
    env = GaitEnv(cfg, num_envs=3, seed=0)
    seen = _commands_over(env, 12)
    changed = np.any(seen[1:] != seen[:-1], axis=2)  # (12, N): did env n's command change at step t+1
    assert np.array_equal(np.flatnonzero(changed.all(axis=1)) + 1, [5, 10])
    assert not changed[[t - 1 for t in range(1, 13) if t not in (5, 10)]].any()
    assert np.all((seen[..., 0] >= 0.0) & (seen[..., 0] <= 3.0))
    env.close()


def test_intervals_differ_per_env_and_a_redraw_follows_the_curriculum(compose):
    cfg = compose(["env.episode_length_s=2.0", "env.command.resample_s=[0.04,0.4]", "constraints.grace_steps=1000",
                   "env.command.vx_levels=[0.0,1.0,2.0]", "env.command.curriculum.enabled=true",
                   "env.command.curriculum.start_max=1.0"])
    env = GaitEnv(cfg, num_envs=8, seed=3)
    first = env.command_countdown.copy()
    assert first.min() >= 2 and first.max() <= 20 and len(set(first.tolist())) > 1
    seen = _commands_over(env, 30)
    assert set(np.unique(seen[..., 0])) <= {0.0, 1.0}  # never above the curriculum's current top
    env.close()


def test_without_resample_s_and_under_pinned_commands_nothing_changes_within_the_episode(compose):
    plain = GaitEnv(compose(["env.episode_length_s=1.0", "constraints.grace_steps=1000"]), num_envs=3, seed=0)
    assert not np.any(np.diff(_commands_over(plain, 12), axis=0))
    plain.close()
    pinned = GaitEnv(compose(["env.episode_length_s=1.0", "env.command.resample_s=[0.02,0.02]",
                              "constraints.grace_steps=1000"]), num_envs=3, seed=0)
    pinned.set_commands([2.0, 0.0, 0.0])
    seen = _commands_over(pinned, 12)
    assert np.all(seen == np.array([2.0, 0.0, 0.0]))
    pinned.close()


def test_resampling_leaves_the_other_random_streams_alone(compose):
    """The redraws have their own stream: the first episode's start commands and reset noise are those of
    a run without resample_s."""
    a = GaitEnv(compose(["env.command.resample_s=[1.0,2.0]"]), num_envs=4, seed=5)
    b = GaitEnv(compose([]), num_envs=4, seed=5)
    assert np.array_equal(a.command, b.command) and np.array_equal(a.state, b.state)
    a.close(), b.close()


@pytest.mark.parametrize("value, message", [("[0.5]", "expected 2 numbers"), ("[0.0,1.0]", "0 < low <= high"),
                                            ("[2.0,1.0]", "0 < low <= high")])
def test_bad_resample_s_is_refused_naming_the_field(compose, value, message):
    from gait_sweep.config import ConfigError

    with pytest.raises(ConfigError, match=rf"env\.command\.resample_s.*{message}"):
        compose([f"env.command.resample_s={value}"])
