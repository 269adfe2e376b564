"""Distillation (train.distill): teachers read from committed exported policies and checked against the
student, each env taught by its own gait's policy, bad teachers refused with the field and file named,
and a real DAgger training whose checkpoints the PPO runner of evaluation reads."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
import torch
from tensordict import TensorDict

from gait_sweep.config import ConfigError
from gait_sweep.run.distill import TeacherSet, load_teachers

REPO = Path(__file__).resolve().parents[1]
POLICIES = REPO / "docs" / "results" / "convergence" / "policies"
TROT, PACE = POLICIES / "trot_100hz_s1", POLICIES / "pace_100hz_s1"
HALF_BOUND = next((REPO / "docs" / "results" / "levers" / "report" / "policies").glob("*gait=half_bound*seed=0"))
STUDENT = ["train=smoke", "control=torque", "gait=all", "gait.gaits=[trot,pace]", "control.prior.kp=0",
           "control.prior.kd=0", "train.algorithm=distill", "gait.mode=free"]  # the teachers' tracker


def teachers(*paths) -> str:
    return "train.distill.teachers=[" + ",".join(f"'{p}'" for p in paths) + "]"


def student(compose, *paths, extra=()):
    return compose([*STUDENT, teachers(*paths), *extra])


def test_teachers_come_in_member_order_and_read_the_whole_observation(compose):
    cfg = student(compose, PACE, TROT)  # given out of order: the env's member index decides
    found = load_teachers(cfg)
    assert [t.gait for t in found] == ["trot", "pace"]
    assert all(t.columns == list(range(63)) for t in found)
    assert found[0].sidecar == TROT / "policy.json"


def test_a_student_told_its_gait_gives_its_teachers_none_of_the_slot(compose):
    cfg = student(compose, TROT, PACE, extra=["env.gait_slots=[trot,pace]"])  # columns 63-64: the student's own
    assert all(t.columns == list(range(63)) for t in load_teachers(cfg))


def test_a_gaitless_teacher_reads_the_student_observation_without_the_gait_slot(compose):
    from gait_sweep.run.distill import _columns
    from gait_sweep.sim import observations

    gaitless = compose(["train=smoke", "control=torque", "gait=none", "control.prior.kp=0", "control.prior.kd=0"])
    cols = _columns("k", Path("x"), gaitless, observations.layout(student(compose, TROT, PACE)))
    assert cols == list(range(54))  # base state, joints, contacts, command, action, heading; no reference


def test_each_env_is_taught_by_the_policy_of_its_own_gait(compose):
    cfg = student(compose, TROT, PACE)
    found = load_teachers(cfg)
    rng = np.random.default_rng(0)
    x = rng.normal(size=(10, 63)).astype(np.float32)
    member = np.array([0, 1, 1, 0, 1, 0, 0, 1, 1, 1])
    obs = TensorDict({"policy": torch.from_numpy(x), "gait_member": torch.from_numpy(member[:, None]).float()},
                     batch_size=[10])
    net = TeacherSet(obs, {"teacher": ["policy", "gait_member"]}, "teacher", 12, [str(t.onnx) for t in found],
                     [t.columns for t in found])
    got = net(obs).numpy()
    for g, t in enumerate(found):
        session = ort.InferenceSession(str(t.onnx), providers=["CPUExecutionProvider"])
        want = session.run(None, {session.get_inputs()[0].name: x})[0]
        np.testing.assert_allclose(got[member == g], want[member == g], rtol=1e-6, atol=1e-6)
    assert not np.allclose(got[member == 0], 0.0)
    assert list(net.state_dict()) == []  # the ONNX files are its weights


def _edited(tmp_path: Path, source: Path, edit) -> Path:
    out = tmp_path / source.name
    shutil.copytree(source, out)
    side = json.loads((out / "policy.json").read_text())
    edit(side)
    (out / "policy.json").write_text(json.dumps(side))
    return out


def _scale(side):
    side["config"]["control"]["action_scale"] = 10.0


def _format(side):
    side["format"] = "someone.else/1"


@pytest.mark.parametrize("case, message", [
    ("missing", "train.distill.teachers[1]: {tmp}/nowhere does not exist"),
    ("untrained", "train.distill.teachers[1]: {hb}/policy.json: a policy of half_bound, not a gait this run "
                  "trains (trot, pace)"),
    ("twice", "train.distill.teachers[1]: {trot0}/policy.json: a second teacher of trot (the first: "
              "{trot}/policy.json)"),
    ("absent", "train.distill.teachers: no teacher for pace (the run trains trot, pace, one teacher each)"),
    ("scale", "train.distill.teachers[1]: {tmp}/pace_100hz_s1/policy.json: control.action_scale is 10.0, the "
              "student's is 20.0"),
    ("step", "train.distill.teachers[1]: {pace200}/policy.json: env.timestep is 0.005, the student's is 0.01"),
    ("format", "train.distill.teachers[1]: {tmp}/pace_100hz_s1/policy.json: format: expected "
               "'gait_sweep.policy/1', got 'someone.else/1'"),
])
def test_a_bad_teacher_is_refused_with_its_field_and_file(compose, tmp_path, case, message):
    paths = {"missing": lambda: [TROT, tmp_path / "nowhere"], "untrained": lambda: [TROT, HALF_BOUND],
             "twice": lambda: [TROT, POLICIES / "trot_100hz_s0"], "absent": lambda: [TROT],
             "scale": lambda: [TROT, _edited(tmp_path, PACE, _scale)],
             "step": lambda: [TROT, POLICIES / "pace_200hz_s0"],
             "format": lambda: [TROT, _edited(tmp_path, PACE, _format)]}[case]()
    with pytest.raises(ConfigError) as err:
        load_teachers(student(compose, *paths))
    assert str(err.value) == message.format(tmp=tmp_path, hb=HALF_BOUND, trot=TROT, trot0=POLICIES / "trot_100hz_s0",
                                            pace200=POLICIES / "pace_200hz_s0")


CLOCKED_RG = REPO / "docs" / "results" / "levers" / "pilots" / "clocked" / "rotary_gallop_s0"  # clocked at 0.3 s


@pytest.mark.parametrize("timing, message", [
    (["gait.mode=clocked", "gait.period_s=0.5"], "gait.period_s is 0.3, the student's rotary_gallop has 0.5"),
    (["gait.mode=free"], "gait.mode is 'clocked', the student's rotary_gallop has 'free'"),
])
def test_a_teacher_timed_otherwise_than_its_student_member_is_refused(compose, timing, message):
    cfg = compose([*STUDENT[:3], "gait.gaits=[rotary_gallop]", *STUDENT[4:-1], teachers(CLOCKED_RG), *timing])
    with pytest.raises(ConfigError) as err:
        load_teachers(cfg)
    assert str(err.value) == f"train.distill.teachers[0]: {CLOCKED_RG}/policy.json: {message}"


def test_a_teacher_at_the_torque_default_teaches_a_student_at_it(compose):
    cfg = compose([*STUDENT[:3], "gait.gaits=[rotary_gallop]", *STUDENT[4:-1], teachers(CLOCKED_RG)])  # the default
    (teacher,) = load_teachers(cfg)
    assert teacher.gait == "rotary_gallop" and len(teacher.columns) == 64


@pytest.mark.parametrize("extra, message", [
    (["control.prior.kp=50", "train.max_iterations=400"],
     "train.distill.teachers: the teachers act in the plain action space, so the fading PD prior must be off while "
     "distilling (control.prior.kp=0 control.prior.kd=0)"),
    (["control.torque_limit.start_fraction=0.5"],
     "train.distill.teachers: the teachers act at the full torque limit, so the torque-limit curriculum must be off "
     "while distilling (control.torque_limit.start_fraction=1)"),
    (["train.distill.gradient_length=3"], "train.distill.gradient_length: 3 must divide "
                                          "train.distill.num_learning_epochs x train.num_steps_per_env (16), or the "
                                          "last steps of each update go untaught"),
    (["train.distill.noise_std=0"], "train.distill.noise_std: must be > 0"),
    (["train.distill.loss=l1"], "train.distill.loss"),
    (["train.distill.teachers=[]"], "train.distill.teachers: train.algorithm is distill, but no teacher is given"),
    (["train.algorithm=ppo"], "train.distill.teachers: 2 given, but train.algorithm is ppo (train=distill, or "
                              "train.algorithm=distill)"),
])
def test_a_distillation_config_is_checked_with_its_field_named(compose, extra, message):
    with pytest.raises(ConfigError) as err:
        student(compose, TROT, PACE, extra=extra)
    assert message in str(err.value)


def test_runs_from_before_distillation_keep_their_config_hash(compose):
    from gait_sweep.policy.export import load_exported
    from gait_sweep.run.job import config_hash

    sidecars = sorted(POLICIES.glob("*/policy.json"))
    before = {f"{g}_{hz}_s{s}" for g in ("trot", "pace") for hz, s in (("100hz", 0), ("100hz", 1), ("200hz", 0))}
    assert before <= {side.parent.name for side in sidecars}  # the six trained before distillation existed
    for side in sidecars:
        assert config_hash(load_exported(side)[0]) == json.loads(side.read_text())["config_hash"], side
    assert config_hash(student(compose, TROT, PACE)) != config_hash(student(compose, TROT, POLICIES / "pace_100hz_s0"))


@pytest.mark.slow
@pytest.mark.parametrize("actor", [["ppo.actor_experts=0"], ["ppo.actor_experts=3"],
                                   ["env.gait_slots=[trot,pace]", "ppo.actor_heads=true"]],
                         ids=["mlp", "mixture", "heads"])
def test_a_distilled_run_learns_and_its_checkpoints_read_as_ppo_ones(compose, tmp_path, capsys, actor):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from gait_sweep.run.evaluation import load_policy
    from gait_sweep.run.train import make_runner, train

    cfg = student(compose, TROT, PACE, extra=["train.num_envs=128", "train.num_steps_per_env=24",
                                              "train.max_iterations=24", "train.save_interval=8", *actor])
    run = tmp_path / "run"
    train(cfg, run)
    record = json.loads((run / "teachers.json").read_text())
    assert list(record) == ["trot", "pace"] and len(record["pace"]["onnx_sha256"]) == 64
    saved = torch.load(run / "model_23.pt", weights_only=True)
    assert saved["iter"] == 23
    for k, v in saved["student_state_dict"].items():
        assert torch.equal(saved["actor_state_dict"][k], v)

    # the behaviour-cloning loss falls as the student is taught (real DAgger updates)
    events = EventAccumulator(str(run))
    events.Reload()
    loss = [e.value for e in events.Scalars("Loss/behavior")]
    assert len(loss) == 24 and np.mean(loss[-4:]) < 0.5 * np.mean(loss[:4])

    # evaluation's PPO runner reads the student as its actor
    runner, env = make_runner(cfg, run_dir=None, num_envs=4)
    obs = env.get_observations()
    with torch.inference_mode():
        ppo_actions = load_policy(runner, run / "model_23.pt")(obs)
    distiller, denv = make_runner(cfg, run_dir=None, num_envs=4, distill=True)
    distiller.load(str(run / "model_23.pt"), load_cfg={"student": True})
    with torch.inference_mode():
        student_actions = distiller.alg.get_policy()(obs)
    env.close()
    denv.close()
    torch.testing.assert_close(ppo_actions, student_actions)

    # a killed run resumes with its student and optimiser
    (run / "model_23.pt").unlink()
    capsys.readouterr()
    train(cfg, run)
    assert "resuming from model_16.pt: iterations 17..23" in capsys.readouterr().out
    assert torch.load(run / "model_23.pt", weights_only=True)["iter"] == 23


@pytest.mark.slow
def test_a_bad_teacher_on_the_command_line_is_one_line_and_claims_nothing(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "gait_sweep", *STUDENT, teachers(TROT, tmp_path / "gone"),
                           f"hydra.run.dir={run}"], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"config error: train.distill.teachers[1]: {tmp_path / 'gone'} does not exist"
    assert not run.exists()
