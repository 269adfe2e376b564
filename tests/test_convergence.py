"""The settings a converged number needs: the evaluation's own physics step, several episodes per cell
with the paper's standstill start among them, and the interval arithmetic of a cell."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from analysis.compute.cells import _measured
from analysis.compute.stats import mean_interval, seeds_to_separate, separation_table
from analysis.render.tables import _cell_text
from gait_sweep.config import ConfigError, eval_decimation


@pytest.mark.parametrize("override, message", [
    ("eval.physics_timestep=0.003", "eval.physics_timestep: 0.003 s does not split the policy step env.dt = 0.02 s"),
    ("eval.physics_timestep=0.0015", "eval.physics_timestep: 0.0015 s does not split the policy step"),
    ("eval.physics_timestep=-0.001", "eval.physics_timestep: must be > 0"),
    ("eval.physics_timestep=0", "eval.physics_timestep: must be > 0"),
])
def test_a_physics_step_that_does_not_split_the_policy_step_is_refused(compose, override, message):
    with pytest.raises(ConfigError) as err:
        compose([override])
    assert f"command-line override {override}" in str(err.value) and message in str(err.value)


def test_the_evaluation_keeps_the_policy_rate_at_any_physics_step(compose):
    assert eval_decimation(compose([])) == (0.001, 20)  # the default: 1 kHz
    assert eval_decimation(compose(["eval.physics_timestep=null"])) == (0.01, 2)  # the training's own
    assert eval_decimation(compose(["eval.physics_timestep=0.03"])) == (0.01, 2)  # never coarser than training's
    assert eval_decimation(compose(["env.timestep=0.0005", "env.decimation=40"])) == (0.0005, 40)
    assert eval_decimation(compose(["eval.physics_timestep=0.0005"])) == (0.0005, 40)
    assert eval_decimation(compose(["env.timestep=0.005", "env.decimation=4", "eval.physics_timestep=0.001"])) == (0.001, 20)


def test_a_stored_config_without_the_standstill_start_reads_as_it_ran(compose, tmp_path):
    """Runs from before eval.standstill_first perturbed every episode: read back, they say so, and their
    config hash is the one they were claimed with (the field hashed as absent)."""
    from gait_sweep.run.job import config_hash
    from gait_sweep.run.rundir import load_run_config

    cfg = compose([])
    assert cfg.eval.standstill_first is True and cfg.eval.num_envs == 5
    stored = OmegaConf.create(json.loads(__import__("gait_sweep.config", fromlist=["x"]).config_json(cfg)))
    del stored.eval["standstill_first"], stored.eval["physics_timestep"]
    (tmp_path / ".hydra").mkdir()
    OmegaConf.save(stored, tmp_path / ".hydra" / "config.yaml")
    old = load_run_config(tmp_path)
    assert old.eval.standstill_first is False and old.eval.physics_timestep is None
    old_flagged = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, standstill_first=False,
                                                                   physics_timestep=None))
    assert config_hash(old) == config_hash(old_flagged) != config_hash(cfg)
    assert config_hash(compose(["eval.physics_timestep=0.0005"])) != config_hash(cfg)
    # as absent: the hash such a run was claimed with before either field existed
    before = json.loads(__import__("gait_sweep.config", fromlist=["x"]).config_json(old_flagged))
    del before["eval"]["standstill_first"], before["eval"]["physics_timestep"]
    import gait_sweep.run.job as job

    real = job.config_json
    job.config_json = lambda _: json.dumps(before)
    try:
        assert job.config_hash(old_flagged) == config_hash(old)
    finally:
        job.config_json = real


def test_a_standstill_env_starts_at_the_exact_stance_and_the_others_keep_their_draws(compose):
    from gait_sweep.sim.env import GaitEnv
    from gait_sweep.sim.robot import stance_qpos

    cfg = compose([])
    plain = GaitEnv(cfg, num_envs=3, seed=4)
    pinned = GaitEnv(cfg, num_envs=3, seed=4)
    pinned.start_noise[0] = 0.0
    plain.reset(), pinned.reset()
    stance = stance_qpos(cfg.robot)
    np.testing.assert_array_equal(pinned.qpos[0, 7:], stance[7:])
    assert np.all(pinned.qvel[0] == 0.0)
    assert not np.allclose(plain.qpos[0, 7:], stance[7:])
    np.testing.assert_array_equal(pinned.state[1:], plain.state[1:])
    plain.close(), pinned.close()


def _checkpoint(cfg, path):
    from gait_sweep.run.train import make_runner

    runner, env = make_runner(cfg, run_dir=None, num_envs=4)
    runner.save(str(path))
    env.close()
    return path


def test_an_evaluation_at_a_finer_step_records_it_and_the_training_step_changes_nothing(compose, tmp_path):
    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.outcome import EvalResult, from_json, to_json

    base = ["train=smoke", "gait=trot", "eval.duration_s=0.3", "eval.num_envs=2", "eval.physics_timestep=null"]
    ckpt = _checkpoint(compose(base), tmp_path / "model_0.pt")
    own = evaluate_checkpoint(compose(base), ckpt)
    same = evaluate_checkpoint(compose(base + ["eval.physics_timestep=0.01"]), ckpt)
    fine = evaluate_checkpoint(compose(base + ["eval.physics_timestep=0.0025"]), ckpt)
    assert (own.physics_timestep, own.decimation, own.standstill_first) == (0.01, 2, True)
    assert (fine.physics_timestep, fine.decimation) == (0.0025, 8)
    assert [c.runs for c in same.commands] == [c.runs for c in own.commands]
    assert [c.energy_j for c in fine.commands] != [c.energy_j for c in own.commands]
    assert all(c.episodes == 2 and len(c.runs) == 2 for c in fine.commands)
    back = from_json(EvalResult, json.loads(json.dumps(to_json(fine))))
    assert (back.physics_timestep, back.decimation) == (0.0025, 8)


def test_a_cells_interval_is_students_t_over_its_episodes():
    iv = mean_interval([1.0, 2.0, 3.0, 4.0])
    # mean 2.5, s = sqrt(5/3), t(0.975, 3) = 3.182446
    half = 3.182446305284263 * math.sqrt(5 / 3) / 2
    assert iv.mean == 2.5 and iv.n == 4
    assert iv.low == pytest.approx(2.5 - half, abs=1e-9) and iv.high == pytest.approx(2.5 + half, abs=1e-9)
    one = mean_interval([0.7, None, float("nan")])
    assert (one.mean, one.low, one.high, one.n) == (0.7, None, None, 1)
    assert mean_interval([]).mean is None


def test_the_seeds_needed_to_tell_two_cells_apart():
    # Cohen's tables for a two-sided t-test at 5% and power 80%: 17 per group at d = 1, 64 at d = 0.5
    assert seeds_to_separate(1.0, 1.0) == 17
    assert seeds_to_separate(0.5, 1.0) == 64
    assert seeds_to_separate(-0.5, 1.0) == 64
    assert seeds_to_separate(0.0, 1.0) is None
    assert seeds_to_separate(1e-4, 1.0) == 1001  # more than the search goes


def test_the_separation_table_uses_the_spread_of_the_seeds_means():
    rows = []
    for gait, means in (("trot", [0.5, 0.6, 0.7]), ("pace", [1.0, 1.1, 1.2])):
        for seed, m in enumerate(means):
            for e in (-0.05, 0.05):  # two episodes per seed around the seed's mean
                rows.append(dict(mode="soft", action="torque", gait=gait, command="{1, 0, 0}", seed=seed,
                                 success=True, cot=m + e))
    sep = separation_table(pd.DataFrame(rows))
    r = sep.iloc[0]
    assert (r.gait_a, r.gait_b) == ("pace", "trot")  # the paper's row order
    assert r.cot_diff == pytest.approx(0.5) and r.pooled_sd == pytest.approx(0.1)
    assert r.seeds_needed == seeds_to_separate(0.5, 0.1) == 3


def test_a_cell_shows_its_interval_and_seed_count():
    sel = pd.DataFrame([dict(success=True, aborted=False, abort_time_s=None, cot=c, gait_match=0.9, runs_gait="trot",
                             seed=s) for s, c in ((0, 1.0), (0, 2.0), (1, 3.0), (1, 4.0))])
    m = _measured(sel, "trot")
    assert m["n_cot"] == 4 and m["n_seeds"] == 2
    row = {**m, "status": "success", "successes": 4, "n": 4, "gait_label": "Trot"}
    assert _cell_text(row) == "2.50 [0.45, 4.55] (success 4/4)"


def test_the_convergence_study_names_a_bad_variant_and_shifts_against_the_finest_step(compose):
    from studies.convergence import settings, with_env, with_shifts

    cfg = compose(["env.timestep=0.005", "env.decimation=4"])
    assert with_env(cfg, "solver.iterations=4").env.solver.iterations == 4
    assert with_env(cfg, "contact.solref=[0.01, 1]").env.contact.solref == [0.01, 1]
    with pytest.raises(ConfigError, match=r"--variants solver\.iters=4: env\.solver has no field 'iters'"):
        with_env(cfg, "solver.iters=4")
    with pytest.raises(ConfigError, match=r"--variants reward\.x=1: solver\.<field>=<value> or contact"):
        with_env(cfg, "reward.x=1")
    plan = settings(cfg, [0.01, 0.005, 0.001, 0.0005], ["contact.noslip_iterations=0"])
    names = [n for n, _ in plan]
    assert names == ["dt=0.005", "dt=0.001", "dt=0.0005", "contact.noslip_iterations=0 @ dt=0.001"]  # none coarser
    variant = plan[-1][1]
    assert variant.env.contact.noslip_iterations == 0 and variant.eval.physics_timestep == 0.001
    assert all(c.eval.num_envs == 5 and c.eval.standstill_first for _, c in plan)
    df = pd.DataFrame([dict(policy="p", vx=1.0, setting="dt=0.005", cot=1.1, speed=0.98),
                       dict(policy="p", vx=1.0, setting="dt=0.0005", cot=1.0, speed=1.0)])
    out = with_shifts(df)
    assert out["cot_shift_pct"].tolist() == pytest.approx([10.0, 0.0])
    assert out["speed_shift_pct"].tolist() == pytest.approx([-2.0, 0.0])


def test_a_run_of_the_old_defaults_is_refused_with_the_overrides_that_resume_it(compose, tmp_path):
    """A sweep command composed at new defaults meets a directory of the old ones: the refusal names the
    stored values, so the command that resumes it can be written down."""
    from gait_sweep.config import config_json
    from gait_sweep.run.job import claim

    old = compose(["train=smoke", "eval.num_envs=3", "eval.standstill_first=false"])
    assert claim(tmp_path, old)
    (tmp_path / ".hydra").mkdir()
    OmegaConf.save(OmegaConf.create(json.loads(config_json(old))), tmp_path / ".hydra" / "config.yaml")
    with pytest.raises(ConfigError) as err:
        claim(tmp_path, compose(["train=smoke"]))
    assert "the stored run has eval.num_envs=3 eval.standstill_first=false)" in str(err.value)
    assert claim(tmp_path, compose(["train=smoke", "eval.num_envs=3", "eval.standstill_first=false"]))


def _rows(policy, gait, train_hz, setting, cots, ran=5, it_s=None):
    return [dict(policy=policy, gait=gait, train_hz=train_hz, setting=setting, vx=v, ran=ran, episodes=5, cot=c,
                 speed=v, iteration_s=it_s) for v, c in zip((1.0, 2.0, 3.0), cots)]


def test_the_summary_condenses_each_policy_variant_and_training_step():
    from studies.convergence import summary, with_shifts

    a = {"policy": "a", "gait": "trot", "train_hz": 100, "it_s": 2.0}
    b = {"policy": "b", "gait": "trot", "train_hz": 200}
    c = {"policy": "c", "gait": "trot", "train_hz": 100, "it_s": 3.0}
    d = {"policy": "d", "gait": "trot", "train_hz": 200}  # a seed that fell at 1 and 3 m/s
    rows = (_rows(**a, setting="dt=0.01", cots=[1.1, 1.2, 1.3]) + _rows(**a, setting="dt=0.001", cots=[1.02, 1.0, 1.0])
            + _rows(**a, setting="dt=0.0005", cots=[1.0, 1.0, 1.0])
            + _rows(**a, setting="solver.iterations=4 @ dt=0.001", cots=[1.02 * 1.05, 1.0, 0.9])
            + _rows(**b, setting="dt=0.005", cots=[2.0, 2.0, 2.0]) + _rows(**b, setting="dt=0.001", cots=[2.0, 2.0, 2.0])
            + _rows(**b, setting="dt=0.0005", cots=[2.0, 2.0, None])
            + _rows(**c, setting="dt=0.01", cots=[1.0, 1.0, 1.0]) + _rows(**c, setting="dt=0.001", cots=[3.0, 3.0, 3.0])
            + _rows(**c, setting="dt=0.0005", cots=[3.0, 3.0, 3.0])
            + _rows(**d, setting="dt=0.0005", cots=[None, 4.0, None]))
    text = summary(with_shifts(pd.DataFrame(rows)))
    lines = text.splitlines()
    assert "| a | 100 Hz | +10.0 / +20.0 / +30.0 | · | +2.0 / +0.0 / +0.0 | 1.000 / 1.000 / 1.000 | 5 / 5 / 5 | 2.00 |" in lines
    assert "| b | 200 Hz | · | +0.0 / +0.0 / - | +0.0 / +0.0 / - | 2.000 / 2.000 / - | 5 / 5 / 5 | - |" in lines
    assert "| largest \\|shift\\| |  | 66.7 | 0.0 | 2.0 |  |  |  |" in lines
    assert "- 100 Hz: 6 of 6" in lines  # a: +10..+30%, c: -66.7% at every speed; too many to name
    assert "- 1 kHz: 0 of 8" in lines and "- 200 Hz: 0 of 2" in lines
    # the variant against the same policy's default at its own step, not against 2 kHz
    assert "| solver.iterations=4 | 1 kHz | 1 | +5.0..+5.0 / +0.0..+0.0 / -10.0..-10.0 |" in lines
    # the training step: mean and range over the policies trained there, the median price of the priced
    assert "| trot | 100 Hz | 2 | 2.000 (1.000..3.000) / 2.000 (1.000..3.000) / 2.000 (1.000..3.000) | 2.50 |" in lines
    assert "| trot | 200 Hz | 2 | 2.000 (2.000..2.000; 1 of 2) / 3.000 (2.000..4.000) / - | - |" in lines


def test_a_policys_price_is_kept_beside_its_evaluations_for_when_its_run_is_gone(tmp_path, monkeypatch):
    import studies.convergence as conv

    run, cache = tmp_path / "run", tmp_path / "out" / "p"
    run.mkdir()
    (run / "config.yaml").write_text("{}")
    monkeypatch.setattr(conv, "CONFIG", "config.yaml")
    monkeypatch.setattr(conv, "iteration_seconds", lambda _: 2.5)
    assert conv.price(run, cache) == 2.5
    assert json.loads((cache / "price.json").read_text()) == {"iteration_s": 2.5, "run": "run"}
    assert conv.price(tmp_path / "exported", cache) == 2.5  # no run directory: the kept price
    assert conv.price(tmp_path / "exported", tmp_path / "out" / "q") is None
