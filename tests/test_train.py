from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from gait_sweep.run.train import make_runner


def _scalars(run_dir: Path) -> dict[str, list[float]]:
    ea = EventAccumulator(str(run_dir))
    ea.Reload()
    return {t: [e.value for e in ea.Scalars(t)] for t in ea.Tags()["scalars"]}


@pytest.mark.slow
def test_smoke_run_writes_tensorboard_checkpoints_and_eval(tmp_path):
    """`python -m gait_sweep train=smoke` end to end, from another working directory."""
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train=smoke", "eval.duration_s=0.5",
                        f"hydra.run.dir={out}"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "it     2/2" in r.stdout and "steps/s" in r.stdout and "vel err" in r.stdout
    tags = _scalars(out)
    for tag in ("Loss/learning_rate", "Policy/mean_std", "Loss/surrogate", "Loss/value"):
        assert len(tags[tag]) == 2, tag
    reward_terms = {t.split("/")[1] for t in tags if t.startswith("Episode_Reward/")}
    from gait_sweep.mdp.rewards import TERMS

    assert reward_terms == {t.name for t in TERMS}
    assert sorted(p.name for p in out.glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]
    results = json.loads((out / "eval.json").read_text())
    assert [c["command"] for c in results["commands"]] == [[3, 0, 0], [2, 0, 0], [1, 0, 0]]
    assert (out / ".hydra" / "config.yaml").is_file()
    assert set(results["commands"][0]["cot"]) == {"signed", "positive", "absolute"}
    assert results["mcap"] == "eval.mcap" and (out / "eval.mcap").is_file() and (out / "train.mcap").is_file()

    # the standalone evaluator re-reads the run's own config; a shorter run goes beside the official one
    official = (out / "eval.json").read_text()
    r2 = subprocess.run([sys.executable, "-m", "gait_sweep.run.evaluate", str(out), "--duration", "0.3"],
                        cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r2.returncode == 0, r2.stderr[-3000:]
    assert "{1, 0, 0}" in r2.stdout and "CoT" in r2.stdout
    assert json.loads((out / "eval_0.3s.json").read_text())["duration_s"] == 0.3 and (out / "eval_0.3s.mcap").is_file()
    assert (out / "eval.json").read_text() == official
    # re-evaluating at the configured duration rewrites the official files
    (out / "eval.mcap").unlink()
    r3 = subprocess.run([sys.executable, "-m", "gait_sweep.run.evaluate", str(out)], cwd=tmp_path, capture_output=True,
                        text=True, timeout=300)
    assert r3.returncode == 0 and (out / "eval.mcap").is_file(), r3.stderr[-3000:]


@pytest.mark.slow
def test_same_seed_same_first_iterations(compose, tmp_path):
    cfg = compose(["train=smoke"])

    def first_losses(tag: str):
        runner, env = make_runner(cfg, tmp_path / tag)
        runner.learn(2)
        env.close()
        params = torch.cat([p.detach().flatten() for p in runner.alg.actor.parameters()])
        return params, _scalars(tmp_path / tag)["Loss/surrogate"]

    pa, la = first_losses("a")
    pb, lb = first_losses("b")
    assert torch.equal(pa, pb)
    assert la == pytest.approx(lb)


def test_runner_config_carries_the_ppo_group_and_is_a_fresh_copy(compose):
    """Each PPO setting reaches rsl-rl's config (an override lands where rsl-rl reads it), and the runner
    may edit the dict it gets without changing the next one."""
    from gait_sweep.run.train import runner_config

    over = {"learning_rate": 1e-3, "gamma": 0.99, "lam": 0.9, "num_learning_epochs": 3, "num_mini_batches": 2,
            "clip_param": 0.3, "desired_kl": 0.02, "entropy_coef": 0.01, "value_loss_coef": 0.5,
            "max_grad_norm": 2.0, "schedule": "fixed"}
    cfg = compose([f"ppo.{k}={v}" for k, v in over.items()] + ["ppo.actor_hidden_dims=[32,16]", "ppo.init_noise_std=0.5"])
    a = runner_config(cfg)
    assert {k: a["algorithm"][k] for k in over} == over
    assert a["actor"]["hidden_dims"] == [32, 16] and a["actor"]["distribution_cfg"]["init_std"] == 0.5
    assert a["critic"]["hidden_dims"] == list(cfg.ppo.critic_hidden_dims)
    assert a["num_steps_per_env"] == cfg.train.num_steps_per_env and a["save_interval"] == cfg.train.save_interval
    a["algorithm"]["learning_rate"] = 1.0
    a["actor"]["hidden_dims"].append(8)
    b = runner_config(cfg)
    assert b["algorithm"]["learning_rate"] == 1e-3 and b["actor"]["hidden_dims"] == [32, 16]


@pytest.mark.slow
def test_two_job_multirun_trains_selects_and_evaluates_each(tmp_path):
    """`python -m gait_sweep -m gait=trot,pace`: one directory per job, named after its overrides,
    each with TensorBoard logs, a selection record and the chosen checkpoint's evaluation."""
    sweep = tmp_path / "grid"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", "gait=trot,pace", "constraints=hard", "train=smoke",
                        "eval.duration_s=0.3", "eval.select.duration_s=0.2", f"hydra.sweep.dir={sweep}"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    jobs = sorted(p.name for p in sweep.iterdir() if p.is_dir() and p.name != "report")
    one_left = r"sweep: job 1 of 2 done \(1 finished, 0 skipped, 0 failed\), about [\d.]+ h left \(gait-sweep status\)\n"
    assert re.search(one_left, r.stdout)
    assert "sweep: job 2 of 2 done (2 finished, 0 skipped, 0 failed)\n" in r.stdout
    # every command-line override names the directory, so runs with another budget never collide
    common = "eval.duration_s=0.3,eval.select.duration_s=0.2"
    assert jobs == [f"constraints=hard,{common},gait={g},train=smoke" for g in ("pace", "trot")]
    for job in jobs:
        out = sweep / job
        assert list(out.glob("events.out.tfevents.*"))
        assert "Metrics/gait_match" in _scalars(out)
        selection = json.loads((out / "selection.json").read_text())
        assert selection["criterion"] == "score" and len(selection["scored"]) == 2
        assert selection["chosen"] in {"model_0.pt", "model_1.pt"}
        results = json.loads((out / "eval.json").read_text())
        assert results["checkpoint"] == selection["chosen"]  # relative to the run: no path of this machine
        assert results["gait"] == job.split("gait=")[1].split(",")[0]
        assert results["aborts"] == ["wrong_contact", "height", "yaw_60"]
        assert all(0.0 <= c["gait_match"] <= 1.0 for c in results["commands"])
        # the HParams tab: the job's settings beside its final metrics, and its config as text
        hp, metrics, text = _hparams(out)
        assert hp["gait.name"] == job.split("gait=")[1].split(",")[0] and hp["constraints.name"] == "hard"
        assert hp["train.max_iterations"] == 2 and not any(k.startswith("robot.") for k in hp)
        vx = results["commands"][0]["command"][0]
        assert {f"eval/vx{vx:g}/speed_error", f"eval/vx{vx:g}/gait_match", "eval/success"} <= set(metrics)
        assert metrics[f"eval/vx{vx:g}/speed_error"] == pytest.approx(results["commands"][0]["mean_tracking_error"])
        assert "gait:" in text and "name: hard" in text
    # runs made before the summary existed get it from their eval.json; a run with one is left alone
    from gait_sweep.run import tb_summary

    first = sweep / jobs[0]
    (summary,) = first.glob("events.out.tfevents.*.summary")
    summary.unlink()
    tb_summary.main([str(sweep)])
    assert len(list(first.glob("events.out.tfevents.*.summary"))) == 1
    assert len(list((sweep / jobs[1]).glob("events.out.tfevents.*.summary"))) == 1
    assert _hparams(first)[0]["gait.name"] == "pace"


def _hparams(run_dir):
    """What TensorBoard's HParams plugin and text plugin read from a run directory's event files."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from tensorboard.plugins.hparams import plugin_data_pb2

    ea = EventAccumulator(str(run_dir), size_guidance={"scalars": 0, "tensors": 0})
    ea.Reload()
    content = ea.PluginTagToContent("hparams")
    start = plugin_data_pb2.HParamsPluginData.FromString(content["_hparams_/session_start_info"]).session_start_info
    hp = {k: v.string_value or v.number_value or v.bool_value for k, v in start.hparams.items()}
    metrics = {t: ea.Scalars(t)[-1].value for t in ea.Tags()["scalars"] if t.startswith("eval/")}
    text = ea.Tensors("config/text_summary")[-1].tensor_proto.string_val[0].decode()
    return hp, metrics, text


class _RunsCodeOnLoad:
    """A pickle payload: unpickling it would create the marker file."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


def test_a_checkpoint_crafted_to_run_code_is_refused(compose, tmp_path):
    from gait_sweep.run.train import CheckpointError

    marker = tmp_path / "pwned"
    evil = tmp_path / "model_0.pt"
    torch.save({"actor_state_dict": _RunsCodeOnLoad(marker), "iter": 0, "infos": None}, evil)
    runner, env = make_runner(compose(["train=smoke"]), None)
    with pytest.raises(CheckpointError, match="weights_only=True"):
        runner.load(str(evil))
    env.close()
    assert not marker.exists()
    # our own checkpoints load fine, written atomically (no .part left behind)
    runner, env = make_runner(compose(["train=smoke"]), tmp_path / "ok")
    (tmp_path / "ok").mkdir()
    runner.save(str(tmp_path / "ok" / "model_0.pt"))
    runner.load(str(tmp_path / "ok" / "model_0.pt"))
    env.close()
    assert [p.name for p in (tmp_path / "ok").iterdir() if p.suffix == ".part"] == []


def test_action_std_floor_reaches_the_distribution(compose):
    from gait_sweep.run.train import runner_config

    cfg = compose(["train=smoke", "ppo.min_std=0.3", "ppo.init_noise_std=1.0"])
    assert runner_config(cfg)["actor"]["distribution_cfg"]["std_range"] == (0.3, 1e6)
    runner, env = make_runner(cfg, run_dir=None)
    actor = runner.alg.actor
    with torch.no_grad():
        actor.distribution.std_param.fill_(0.05)  # what a collapsing policy would learn
    actor(env.get_observations(), stochastic_output=True)
    assert float(actor.distribution.std.detach().min()) == pytest.approx(0.3)
    env.close()


@pytest.mark.slow
def test_update_precision_and_compile_reach_rsl_rl(compose):
    """ppo.mixed_precision and ppo.compile_mode are rsl-rl's own switches (the algorithm's
    use_mixed_precision, the runner's torch_compile_mode); a bfloat16 update trains and changes the
    weights differently from the fp32 one (so it is a recipe change, hashed as such)."""
    from gait_sweep.run.job import config_hash
    from gait_sweep.run.train import runner_config

    plain = compose(["train=smoke"])
    bf16 = compose(["train=smoke", "ppo.mixed_precision=true"])
    assert runner_config(plain)["algorithm"]["use_mixed_precision"] is False
    assert runner_config(plain)["torch_compile_mode"] is None
    assert runner_config(compose(["ppo.compile_mode=default"]))["torch_compile_mode"] == "default"
    assert config_hash(bf16) != config_hash(plain)
    weights = []
    for cfg in (plain, bf16):
        runner, env = make_runner(cfg, run_dir=None)
        assert runner.alg.use_mixed_precision is cfg.ppo.mixed_precision
        runner.learn(1)
        weights.append(torch.cat([p.detach().flatten() for p in runner.alg.actor.parameters()]))
        env.close()
    assert not torch.equal(weights[0], weights[1])


def test_the_iteration_clock_moves_the_schedules_at_each_iterations_first_step():
    """rsl-rl steps the env num_steps_per_env times an iteration: the schedules hear the resumed
    run's first iteration at once and each later one at its first step, never mid-rollout."""
    from gait_sweep.run.train import IterationClock

    heard = []
    clock = IterationClock(5, 3, (heard.append,))
    assert heard == [5]
    for step in range(9):
        clock()
        assert heard[-1] == 5 + step // 3
    assert heard == [5, 6, 7]


def _feed(writer, step: int, reward: float) -> None:
    """One iteration's scalars in the order rsl-rl's Logger.log files them."""
    for tag, value in (("Metrics/lin_vel_error", 0.25), ("Metrics/gait_match", 0.5), ("Loss/surrogate", -0.1),
                       ("Loss/learning_rate", 3e-4), ("Perf/total_fps", 9000.0), ("Perf/collection_time", 1.5),
                       ("Perf/learning_time", 2.5), ("Train/mean_reward", reward), ("Train/mean_episode_length", 80.0)):
        writer.add_scalar(tag, torch.tensor(value) if tag.startswith("Metrics") else value, step)


def test_the_training_writer_prints_a_line_per_iteration_and_purges_a_resumed_runs_events(tmp_path):
    """Every scalar reaches TensorBoard (the "/time" series too, against the seconds trained), one line
    per iteration with its ETA, and a writer opened where events exist hides the old ones from its
    first step on."""
    import io

    from gait_sweep.run.training_writer import TrainingWriter

    first = TrainingWriter(str(tmp_path), total_iterations=4)
    first.out = io.StringIO()
    for step in range(3):
        _feed(first, step, reward=float(step))
    first.stop()
    lines = first.out.getvalue().splitlines()
    assert len(lines) == 3 and lines[0].startswith("it     1/4 [00:04<00:12,  4.00s/it] |    9000 steps/s "
                                                   "(collect 1.50s learn 2.50s)")  # 4 s an iteration, 3 to go
    assert "reward     0.00 | ep len     80 | vel err 0.250 m/s | gait match 0.50 | lr 3.0e-04" in lines[0]
    assert lines[2].startswith("it     3/4 [00:12<00:04,  4.00s/it]")
    assert (first.collect_s, first.learn_s) == (4.5, 7.5)
    resumed = TrainingWriter(str(tmp_path), total_iterations=4)
    resumed.out = io.StringIO()
    for step in (1, 2, 3):
        _feed(resumed, step, reward=10.0 + step)
    resumed.stop()
    scalars = _scalars(tmp_path)
    assert scalars["Train/mean_reward"] == [0.0, 11.0, 12.0, 13.0]  # iterations 1-2 of the first writer purged
    assert scalars["Metrics/gait_match"] == [0.5] * 4 and len(scalars["Train/mean_reward/time"]) >= 3


def test_an_iteration_with_no_episode_ended_is_printed_when_the_next_begins(tmp_path):
    import io

    from gait_sweep.run.training_writer import TrainingWriter

    w = TrainingWriter(str(tmp_path), total_iterations=2)
    w.out = io.StringIO()
    for tag in ("Loss/learning_rate", "Perf/total_fps", "Perf/collection_time", "Perf/learning_time"):
        w.add_scalar(tag, 1.0, 0)
    assert w.out.getvalue() == ""
    _feed(w, 1, reward=2.0)
    w.stop()
    lines = w.out.getvalue().splitlines()
    assert len(lines) == 2 and "reward      n/a | ep len    n/a | vel err n/a m/s | lr" in lines[0]


@pytest.mark.slow
def test_a_resumed_run_goes_on_from_the_curriculum_its_checkpoint_reached(compose, tmp_path, capsys):
    from gait_sweep.run.train import ENV_STATE, train

    cfg = compose(["train=smoke", "gait=trot", "env.command.curriculum.enabled=true", "train.max_iterations=4",
                   "train.save_interval=2"])
    run = tmp_path / "run"
    train(cfg, run)
    state = torch.load(run / "model_3.pt", weights_only=True)["infos"][ENV_STATE]
    assert state["curriculum_vx_max"] < 2.5 and len(state["gait_running_match"]) == 1
    # as if the run had been killed after reaching 2.5 m/s by model_2
    saved = torch.load(run / "model_2.pt", weights_only=True)
    saved["infos"][ENV_STATE]["curriculum_vx_max"] = 2.5
    torch.save(saved, run / "model_2.pt")
    (run / "model_3.pt").unlink()
    train(cfg, run)
    assert "resuming from model_2.pt" in capsys.readouterr().out
    assert torch.load(run / "model_3.pt", weights_only=True)["infos"][ENV_STATE]["curriculum_vx_max"] >= 2.5
