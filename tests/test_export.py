"""Exported policies: the ONNX graph equals the torch policy, the standalone runner (gait_sweep/policy/replay.py)
reproduces the env's evaluation, a bad sidecar is refused with its field named, and `evaluate` takes an
exported policy with no run directory."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
import torch
from tensordict import TensorDict

from gait_sweep.mdp.footfall import GAIT_NAMES
from gait_sweep.policy.export import export_policy, exported_policies, load_exported
from gait_sweep.policy.replay import Replay, SidecarError, load_sidecar

REPO = Path(__file__).resolve().parents[1]
REPLAY = REPO / "gait_sweep" / "policy" / "replay.py"


def torch_actions(cfg, checkpoint: Path, obs: np.ndarray) -> np.ndarray:
    """The run's deterministic torch policy on observations (N, obs size), as evaluation loads it."""
    from gait_sweep.run.evaluation import load_policy
    from gait_sweep.run.train import make_runner

    runner, env = make_runner(cfg, run_dir=None, num_envs=1)
    try:
        policy = load_policy(runner, checkpoint)
        with torch.inference_mode():
            return policy(TensorDict({"policy": torch.as_tensor(obs)}, batch_size=[len(obs)])).numpy()
    finally:
        env.close()


def _checkpoint(cfg, path: Path) -> Path:
    """A checkpoint whose normaliser has seen data (so the graph's normalisation is not the identity)."""
    from gait_sweep.run.train import make_runner

    runner, env = make_runner(cfg, run_dir=None, num_envs=4)
    obs = torch.randn(256, env.obs_size) * 3 + 1
    runner.alg.get_policy().update_normalization(TensorDict({"policy": obs}, batch_size=[256]))
    runner.save(str(path))
    env.close()
    return path


def exported_policy(overrides: list[str], out: Path) -> tuple:
    """(config, checkpoint, export files) of an untrained policy of these overrides, its normaliser fed."""
    from gait_sweep.config import compose_config

    cfg = compose_config(overrides)
    ckpt = _checkpoint(cfg, out / "model_0.pt")
    return cfg, ckpt, export_policy(cfg, ckpt, out / "export")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    # the evaluation at the default 1 kHz (train=smoke alone evaluates at the training step)
    return exported_policy(["train=smoke", "gait=trot", "control=torque", "control.prior.end_iteration=1",
                            "eval.physics_timestep=0.001", "eval.num_envs=5"], tmp_path_factory.mktemp("export"))


def test_the_onnx_policy_equals_the_torch_policy(exported):
    cfg, ckpt, files = exported
    side = json.loads(files["sidecar"].read_text())
    rng = np.random.default_rng(0)
    obs = (rng.normal(size=(64, side["observation"]["size"])) * 2).astype(np.float32)
    session = ort.InferenceSession(str(files["onnx"]), providers=["CPUExecutionProvider"])
    ours = session.run(None, {session.get_inputs()[0].name: obs})[0]
    np.testing.assert_allclose(ours, torch_actions(cfg, ckpt, obs), atol=1e-5, rtol=0)
    assert side["observation"]["normaliser"]["in_graph"] and len(side["observation"]["normaliser"]["mean"]) == obs.shape[1]
    assert not list(files["onnx"].parent.glob("*.data"))  # one self-contained file


def test_the_sidecar_says_what_a_runner_needs(exported):
    cfg, _, files = exported
    side = load_sidecar(files["sidecar"])
    assert [t["name"] for t in side["observation"]["terms"]] == [
        "base_lin_vel", "base_ang_vel", "projected_gravity", "joint_pos", "joint_vel", "foot_contact", "command",
        "last_action", "heading", "gait_reference"]
    assert side["action"]["mode"] == "torque" and side["action"]["torque_limit"] == 80.0
    assert side["action"]["scale"] == 20.0 and side["action"]["clip"] == 4.0
    assert (side["policy_dt"], side["physics_timestep"], side["decimation"]) == (0.02, 0.01, 2)
    assert side["eval_physics_timestep"] == 0.001
    assert side["gait"]["members"][0]["sequence"] == [["LF", "RH"], ["RF", "LH"]]
    assert side["joints"][:3] == ["LF_HAA", "LF_HFE", "LF_KFE"] and len(side["robot_config_hash"]) == 16
    total = sum(p.stat().st_size for p in files.values())
    assert total < 500_000


@pytest.fixture(scope="module")
def exported_slots(tmp_path_factory):
    """A two-gait policy told its gait by the gait slot, exported."""
    return exported_policy(["train=smoke", "gait=all", "gait.gaits=[trot,pace]", "env.gait_slots=[pace,trot]",
                            "control=torque", "control.prior.end_iteration=1", "eval.physics_timestep=0.001",
                            "eval.num_envs=2", "eval.duration_s=1.0", "eval.commands=[[1.0,0.0,0.0]]"],
                           tmp_path_factory.mktemp("export_slots"))


def test_the_runner_reads_the_gait_slot_as_the_env_does(exported_slots):
    """The sidecar names the slots; the runner's episode of each gait is the env's, slot included."""
    from gait_sweep.run.evaluation import evaluate_checkpoint

    files = exported_slots[2]
    side = load_sidecar(files["sidecar"])
    (slot,) = [t for t in side["observation"]["terms"] if t["name"] == "gait_slot"]
    assert slot["slots"] == ["pace", "trot"] and slot["columns"] == [64, 66]
    cfg, onnx_path = load_exported(files["sidecar"])
    runs = {c.gait: c.runs[0] for c in evaluate_checkpoint(cfg, onnx_path).commands}
    ours = {gait: Replay(files["sidecar"], gait=gait).run((1.0, 0.0, 0.0), 1.0) for gait in ("trot", "pace")}
    for gait, run in ours.items():
        assert run["mean_forward_speed"] == pytest.approx(runs[gait].mean_forward_speed, rel=1e-4, abs=1e-6)
        assert run["energy_j"]["absolute"] == pytest.approx(runs[gait].energy_j["absolute"], rel=1e-4)
    assert ours["trot"]["energy_j"]["absolute"] != ours["pace"]["energy_j"]["absolute"]  # the slot reaches the policy


def test_a_policy_told_its_gait_starts_a_run_only_with_its_slots_in_their_order(exported_slots):
    from gait_sweep.config import ConfigError, compose_config
    from gait_sweep.run.warmstart import read_init_policy

    files = exported_slots[2]

    def run(slots: str):
        return compose_config(["train=finetune", "control=torque", "gait=all", "gait.gaits=[trot,pace]",
                               f"env.gait_slots={slots}", f"train.init_policy={files['sidecar'].parent}"])

    assert read_init_policy(run("[pace,trot]")).sidecar == files["sidecar"]
    with pytest.raises(ConfigError, match=re.escape("env.gait_slots is ['pace', 'trot'], this run's is ['trot', 'pace']")):
        read_init_policy(run("[trot,pace]"))


def test_a_gait_slot_wider_than_its_slots_is_refused(exported_slots, tmp_path):
    side = json.loads(exported_slots[2]["sidecar"].read_text())
    side["observation"]["terms"][-1]["slots"] = ["pace"]
    bad = tmp_path / "policy.json"
    bad.write_text(json.dumps(side))
    with pytest.raises(SidecarError, match=re.escape(f"{bad}: observation.terms[10].width: one column per slot (1), got 2")):
        load_sidecar(bad)


def test_the_runner_reproduces_the_envs_episode_from_the_standstill(exported):
    """Same model, same start, same policy: the runner's episode is the env's standstill episode."""
    from gait_sweep.run.evaluation import evaluate_checkpoint

    _, _, files = exported
    cfg, onnx_path = load_exported(files["sidecar"])
    import dataclasses

    cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, num_envs=2, duration_s=1.0, commands=[[1.0, 0, 0]]))
    env_run = evaluate_checkpoint(cfg, onnx_path).commands[0].runs[0]
    ours = Replay(files["sidecar"]).run((1.0, 0.0, 0.0), 1.0)
    assert ours["time_s"] == env_run.time_s and ours["abort_reason"] == env_run.abort_reason
    assert ours["mean_forward_speed"] == pytest.approx(env_run.mean_forward_speed, rel=1e-4, abs=1e-6)
    for k, e in env_run.energy_j.items():
        assert ours["energy_j"][k] == pytest.approx(e, rel=1e-4)
    assert ours["gait_match"] == pytest.approx(env_run.gait_match, abs=1e-9)


@pytest.mark.parametrize("edit, field", [
    (lambda s: s.pop("action"), "action: missing"),
    (lambda s: s.pop("decimation"), "decimation: missing"),
    (lambda s: s["observation"]["terms"][3].update(width=11), "observation.terms[3].width: joint_pos takes 12, got 11"),
    (lambda s: s["observation"].update(size=70), "observation.size: 70, but its terms add up to 64"),
    (lambda s: s["observation"]["terms"][0].update(name="lidar"), "observation.terms[0].name: unknown term 'lidar'"),
    (lambda s: s["action"].update(mode="velocity"), "action.mode: torque or pd, got 'velocity'"),
    (lambda s: s.update(decimation=3), "decimation: 3 physics steps of 0.01 s do not make the policy step 0.02 s"),
])
def test_a_bad_sidecar_is_refused_with_its_field_named(exported, tmp_path, edit, field):
    side = json.loads(exported[2]["sidecar"].read_text())
    edit(side)
    bad = tmp_path / "policy.json"
    bad.write_text(json.dumps(side))
    with pytest.raises(SidecarError) as err:
        load_sidecar(bad)
    assert str(err.value) == f"{bad}: {field}"


def test_a_sidecar_from_elsewhere_is_refused_before_evaluation(tmp_path):
    from gait_sweep.config import ConfigError

    bad = tmp_path / "policy.json"
    bad.write_text(json.dumps({"format": "another/1"}))
    with pytest.raises(ConfigError, match=r"policy\.json: format: expected 'gait_sweep.policy/1'"):
        load_exported(bad)
    assert exported_policies(tmp_path) == [bad] and exported_policies(bad) == [bad]


def test_evaluate_takes_an_exported_policy_at_another_physics_step(exported, capsys):
    from gait_sweep.run import evaluate

    folder = exported[2]["sidecar"].parent
    evaluate.main([str(folder), "eval.duration_s=0.3", "eval.num_envs=1", "eval.physics_timestep=0.005", "--no-mcap"])
    out = json.loads((folder / "eval_duration_s=0.3_num_envs=1_physics_timestep=0.005.json").read_text())
    assert (out["physics_timestep"], out["decimation"]) == (0.005, 4)
    assert out["checkpoint"] == "policy.onnx" and len(out["commands"]) == 3  # beside it, named relative


def test_a_job_kept_without_its_checkpoints_acts_from_its_policy(tmp_path):
    """A committed job holds its config record, selection and policy, no model_*.pt: evaluate, schedule and
    animate take it, alone or as a folder of such jobs, as the exported policy it is."""
    import shutil

    from gait_sweep.policy.export import policy_source
    from gait_sweep.run import evaluate

    job = "constraints=soft,control=torque,gait=trot,seed=0"
    kept = shutil.copytree(REPO / "docs/torque_clocked/jobs" / job, tmp_path / "grid" / job)
    assert (kept / ".hydra/config.yaml").is_file() and (kept / "selection.json").is_file()
    name, _, policy = policy_source(kept)
    assert (name, policy) == (job, kept / "policy.onnx")
    for source in (kept, kept.parent):
        evaluate.main([str(source), "eval.duration_s=0.3", "eval.num_envs=1", "--no-mcap"])
        out = kept / "eval_duration_s=0.3_num_envs=1.json"
        assert json.loads(out.read_text())["checkpoint"] == "policy.onnx"
        out.unlink()


def test_a_kits_finished_jobs_are_evaluated_from_their_export_and_a_damaged_one_costs_the_others_nothing(
        tmp_path, capsys):
    """A kit keeps a finished job's policy in its export/: a sweep of such jobs is evaluated from them,
    each job's results at its own root, where a report reads them; a damaged job is one line and the
    command's status, not the end of the others."""
    import shutil

    from gait_sweep.run import evaluate

    kit = REPO / "docs/pd_clocked/kit"
    good, bad = (f"constraints=soft,control=pd,gait.mode=clocked,gait.period_s=0.3,gait={g},seed=0,"
                 "train.max_iterations=650" for g in ("canter", "half_bound"))
    for job in (good, bad):
        shutil.copytree(kit / job, tmp_path / "sweep" / job)
    (tmp_path / "sweep" / bad / "export" / "policy.onnx").unlink()
    with pytest.raises(SystemExit) as stop:
        evaluate.main([str(tmp_path / "sweep"), "eval.duration_s=0.3", "eval.num_envs=1", "--no-mcap"])
    err = capsys.readouterr().err.splitlines()
    assert stop.value.code == 2 and len(err) == 2 and "policy.onnx is not beside it" in err[0] and bad in err[0]
    assert err[1] == "error: 1 of 2 jobs not evaluated (see above); the others were"
    out = tmp_path / "sweep" / good / "eval_duration_s=0.3_num_envs=1.json"
    assert json.loads(out.read_text())["checkpoint"] == "export/policy.onnx"
    assert not (tmp_path / "sweep" / good / "export" / out.name).exists()


@pytest.mark.slow
def test_the_runner_needs_neither_torch_nor_rsl_rl_nor_gait_sweep(exported):
    """Run as a copied file would be: those modules cannot even be imported."""
    block = ("import sys, runpy\n"
             "class Block:\n"
             "    def find_spec(self, name, path=None, target=None):\n"
             "        if name.split('.')[0] in ('torch', 'rsl_rl', 'gait_sweep', 'tensordict'):\n"
             "            raise ImportError('blocked: ' + name)\n"
             "sys.meta_path.insert(0, Block())\n"
             f"sys.argv = ['replay.py', {str(exported[2]['sidecar'])!r}, '--duration', '0.2']\n"
             f"runpy.run_path({str(REPLAY)!r}, run_name='__main__')\n")
    r = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, timeout=120, cwd="/")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["physics_timestep"] == 0.001  # the evaluation's step


def test_an_animation_is_written_as_a_real_mp4_and_a_gif_in_one_palette(tmp_path):
    import imageio.v3 as iio
    from PIL import Image

    from analysis.render.animation import PALETTE_COLOURS, write_animation

    rng = np.random.default_rng(1)
    frames = [np.clip(rng.normal(128, 60, (270, 320, 3)), 0, 255).astype(np.uint8) for _ in range(10)]
    write_animation(frames, tmp_path / "clip.mp4", 0.04)
    back = iio.imread(tmp_path / "clip.mp4")
    assert back.shape == (10, 270, 320, 3)
    assert abs(iio.immeta(tmp_path / "clip.mp4")["fps"] - 25.0) < 1e-6
    write_animation(frames, tmp_path / "clip.gif", 0.04)
    gif = Image.open(tmp_path / "clip.gif")
    colours = set()
    for k in range(gif.n_frames):
        gif.seek(k)
        colours |= set(map(tuple, np.asarray(gif.convert("RGB")).reshape(-1, 3)))
    # one palette for the clip: every frame's colours come from the same PALETTE_COLOURS
    assert gif.n_frames == 10 and len(colours) <= PALETTE_COLOURS


def test_a_policy_is_animated_at_any_command_and_duration(exported, tmp_path):
    from analysis.render.animation import animate_all, caption, read_clip
    from gait_sweep.policy.animate import episode_log

    log = episode_log(exported[2]["sidecar"].parent, 2.0, 0.5, tmp_path)
    clip = read_clip(log, 2.0, clip_s=0.5)
    assert clip.label.startswith("{2, 0, 0}") and len(clip.time_s) >= 1
    text = caption(clip)  # in every frame: the gait commanded, the command, what the classifier saw, the speed
    assert text.startswith("trot at {2, 0, 0} | footfalls: ") and text.endswith(" m/s")
    # named from every physics step of the clip, as eval.json names an episode, not from its frames alone
    assert f"footfalls: {clip.named.replace('_', ' ')} |" in text and clip.named in GAIT_NAMES
    done = animate_all([(log, tmp_path / "a.mp4")], 2.0, "matplotlib", clip_s=0.5)
    assert done[tmp_path / "a.mp4"].frames == len(clip.time_s)


def test_an_animation_to_an_unknown_format_is_refused_before_any_episode_runs(tmp_path, capsys):
    from gait_sweep.policy.animate import main

    with pytest.raises(SystemExit, match=r"out\.xyz: the output is a \.gif or an \.mp4"):
        main([str(COMMITTED / "policies" / "trot_100hz_s0"), str(tmp_path / "out.xyz")])
    assert capsys.readouterr().out == "" and list(tmp_path.iterdir()) == []  # no env was built


COMMITTED = REPO / "docs" / "results" / "convergence"


@pytest.mark.parametrize("name", ["trot_100hz_s0", "pace_100hz_s0", "trot_100hz_s1"])
def test_the_runner_reproduces_a_committed_walking_policys_evaluation(name):
    """A real policy of the convergence study, from the committed files alone: the standalone runner's
    10 s episode at 1 m/s from the standstill, at 1 kHz, against the env's (its committed evaluation)."""
    side = COMMITTED / "policies" / name / "policy.json"
    evaluation = json.loads((COMMITTED / name / "dt=0.001.json").read_text())
    env_run = next(c for c in evaluation["commands"] if c["command"][0] == 1.0)["runs"][0]  # the standstill
    ours = Replay(side, physics_timestep=0.001).run((1.0, 0.0, 0.0), 10.0)
    assert not ours["aborted"] and not env_run["aborted"]
    assert ours["mean_forward_speed"] == pytest.approx(env_run["mean_forward_speed"], rel=0.02)
    assert ours["cot"]["signed"] == pytest.approx(env_run["cot"]["signed"], rel=0.03)
