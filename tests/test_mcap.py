"""Per-step MCAP logs: every channel round-trips, CoT recomputes from the file alone, the index is
valid for Foxglove, and an unfinished file is recovered as far as its complete chunks go."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader

from gait_sweep.logs.mcap_log import PART_SUFFIX, STEP_SCHEMA, McapLog, is_complete, logged_episodes, read_mcap
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, cost_of_transport, logged_energy
from gait_sweep.run.outcome import to_json

COMMANDS = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """A smoke-trained trot policy evaluated for 1 s at two commands, 2 envs each, with its MCAP log."""
    from gait_sweep.config import compose_config
    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.train import train

    run = tmp_path_factory.mktemp("run")
    # a smoke policy hardly moves: a 1 mm threshold gives its few centimetres a CoT to recompute
    cfg = compose_config(["train=smoke", "gait=trot", f"eval.commands={json.dumps(COMMANDS)}", "eval.num_envs=2",
                          "eval.min_distance_m=0.001"])
    train(cfg, run)
    results = evaluate_checkpoint(cfg, run / "model_1.pt", duration_s=1.0, mcap_path=run / "eval.mcap")
    return run, cfg, results


@pytest.mark.slow
def test_every_channel_round_trips(evaluated):
    run, cfg, results = evaluated
    log = read_mcap(run / "eval.mcap")
    assert log.complete and log.message_count == results.mcap_messages
    assert not (run / ("eval.mcap" + PART_SUFFIX)).exists()
    n = len(COMMANDS) * 2
    per_env = ("step", "episode", "robot", "arrows")
    assert {f"/env{i}/{t}" for i in range(n) for t in per_env} | {"/tf", "/floor"} == set(log.messages)
    assert log.schemas["/tf"] == "foxglove.FrameTransform" and log.schemas["/env0/step"] == "gait_sweep.Step"
    step = log.topic("/env0/step")[0]
    assert set(step) == set(STEP_SCHEMA["properties"])
    assert len(step["joints"]["position"]) == 12 and len(step["feet"]["force"]) == 4
    assert np.array(step["substeps"]["joint_torque"]).shape == (cfg.env.decimation, 12)
    contact = np.array(step["substeps"]["foot_contact"])
    assert contact.shape == (cfg.env.decimation, 4) and contact.dtype == bool
    # the policy step's contacts are those of its last physics step, and the footfalls are named from all
    assert all(s["substeps"]["foot_contact"][-1] == s["feet"]["contact"] for s in log.topic("/env0/step"))
    assert {r.footfall["sample_s"] for c in results.commands for r in c.runs} == {cfg.env.timestep}
    assert set(step["rewards"]) == {"lin_vel", "ang_vel", "joint_torque", "joint_speed", "foot_clearance",
                                    "foot_slip", "smoothness", "orientation", "air_time", "z_acc", "gait", "swing_height",
                                    "stray_touchdown"}
    assert set(step["energy"]) == set(ENERGY_DEFINITIONS)
    assert len(step["desired_contact"]) == 4 and step["command"] == COMMANDS[0]
    steps = int(round(1.0 / cfg.env.dt))
    for i, run_i in enumerate(r for c in results.commands for r in c.runs):
        # an env logs its evaluation episode and nothing after it: an aborted one stops at its abort
        assert len(log.topic(f"/env{i}/episode")) == 1
        assert len(log.topic(f"/env{i}/step")) == (round(run_i.time_s / cfg.env.dt) if run_i.aborted else steps)
    # one transform per body (base + 12 links) per env per step, all hanging off "world"
    tf = log.topic("/tf")
    frames = {m["child_frame_id"] for m in tf}
    assert {f"env0/{b}" for b in ("base", "LF_THIGH", "RH_SHANK")} <= frames and len(frames) == 13 * n
    assert {m["parent_frame_id"] for m in tf} == {"world"}
    assert set(tf[0]["rotation"]) == {"x", "y", "z", "w"} and set(tf[0]["timestamp"]) == {"sec", "nsec"}
    assert log.metadata["gait_sweep.envs"]["env0"].startswith("{1, 0, 0}")
    assert json.loads(log.metadata["gait_sweep.config"]["json"])["gait"]["name"] == "trot"


def test_cot_recomputed_from_the_mcap_equals_the_online_one(evaluated):
    run, cfg, results = evaluated
    log = read_mcap(run / "eval.mcap")
    runs = [r for c in results.commands for r in c.runs]
    checked = 0
    for i, online in enumerate(runs):
        start, steps = logged_episodes(log, i)[0]
        steps = steps[: int(round(online.time_s / cfg.env.dt))]  # the evaluated episode, to its abort
        tau = np.concatenate([s["substeps"]["joint_torque"] for s in steps])
        q = np.concatenate([s["substeps"]["joint_position"] for s in steps])
        d = float(np.linalg.norm(np.subtract(steps[-1]["base"]["position"][:2], start["start_position"][:2])))
        assert d == pytest.approx(online.distance_m, rel=1e-12, abs=1e-15)
        for k in ENERGY_DEFINITIONS:
            e = logged_energy(start["start_joint_position"], tau, q, k)
            assert e == pytest.approx(online.energy_j[k], rel=1e-9)
            assert steps[-1]["energy"][k] == pytest.approx(online.energy_j[k], rel=1e-12)
            cot = cost_of_transport(e, start["mass"], d, min_distance=results.min_distance_m)
            if online.cot[k] is None:
                assert cot is None
            else:
                assert cot == pytest.approx(online.cot[k], rel=1e-9)
                checked += 1
    assert checked > 0


def test_cot_is_not_defined_below_the_distance_threshold(evaluated):
    _, _, results = evaluated
    runs = [r for c in results.commands for r in c.runs]
    for r in runs:
        for k in ENERGY_DEFINITIONS:
            assert (r.cot[k] is None) == (r.distance_m < results.min_distance_m)
    json.dumps(to_json(results), allow_nan=False)  # eval.json never holds inf or NaN


@pytest.mark.slow
def test_a_zero_distance_run_has_cot_not_defined(compose, tmp_path, capsys):
    """A run held in place (command 0, and a threshold above anything a standing robot drifts) reports
    CoT "not defined" (None, null in eval.json) under every definition, and the report says n/d."""
    from gait_sweep.run.evaluation import evaluate_checkpoint, print_report
    from gait_sweep.run.train import make_runner

    cfg = compose(["train=smoke", "eval.commands=[[0.0,0.0,0.0]]", "eval.min_distance_m=1.0"])
    runner, env = make_runner(cfg, tmp_path)
    runner.save(str(tmp_path / "model_0.pt"))
    env.close()
    results = evaluate_checkpoint(cfg, tmp_path / "model_0.pt", duration_s=0.5)
    entry = results.commands[0]
    assert entry.cot == {k: None for k in ENERGY_DEFINITIONS}
    assert json.loads(json.dumps(to_json(results)))["commands"][0]["cot"]["signed"] is None
    capsys.readouterr()
    print_report(results)
    row = next(line for line in capsys.readouterr().out.splitlines() if line.strip().startswith("{0, 0, 0}"))
    assert row.split()[5:8] == ["n/d", "n/d", "n/d"]


def test_file_passes_an_indexed_read_with_foxglove_schema_names(evaluated):
    run, _, _ = evaluated
    with open(run / "eval.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None and summary.chunk_indexes
        assert {s.name for s in summary.schemas.values()} == {"gait_sweep.Step", "gait_sweep.Episode",
                                                              "foxglove.FrameTransform", "foxglove.SceneUpdate"}
        assert {s.encoding for s in summary.schemas.values()} == {"jsonschema"}
        assert {c.message_encoding for c in summary.channels.values()} == {"json"}
        assert {ci.compression for ci in summary.chunk_indexes} == {"zstd"}
        assert summary.statistics.message_count == sum(1 for _ in reader.iter_messages())
        tf_schema = next(s for s in summary.schemas.values() if s.name == "foxglove.FrameTransform")
        props = json.loads(tf_schema.data)["properties"]
        assert set(props) == {"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}


def test_training_logs_its_first_env(evaluated):
    run, cfg, _ = evaluated
    log = read_mcap(run / "train.mcap")
    assert log.complete and set(log.messages) == {"/env0/step", "/env0/episode", "/env0/robot", "/env0/arrows",
                                                  "/tf", "/floor"}
    # training logs every episode of its env, each with its own index
    assert [m["episode"] for m in log.topic("/env0/episode")] == list(range(len(log.topic("/env0/episode"))))
    assert len(log.topic("/env0/step")) == cfg.train.num_steps_per_env * cfg.train.max_iterations


WRITER = """
import sys, time
from gait_sweep.logs.mcap_log import McapLog
log = McapLog(sys.argv[1], chunk_size=4096)
for i in range(100000):
    log.write("/env0/step", "gait_sweep.Step", {"step": i, "time": i * 0.02, "pad": "x" * 64}, i * 20_000_000)
    if i == 3000:
        print("written", flush=True)
        time.sleep(60)
"""


@pytest.mark.slow
def test_a_file_killed_mid_write_is_partly_recovered(tmp_path):
    path = tmp_path / "killed.mcap"
    p = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "written"
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert not path.exists()  # never renamed into place
    log = read_mcap(path.with_name(path.name + PART_SUFFIX))
    assert not log.complete and "incomplete" in log.note
    steps = [m["step"] for m in log.topic("/env0/step")]
    assert 0 < len(steps) <= 3001 and steps == list(range(len(steps)))  # a clean prefix
    assert 0 < log.bytes_read <= log.bytes_total


def test_a_truncated_file_is_read_up_to_its_last_complete_chunk(tmp_path, evaluated):
    run, _, results = evaluated
    # the evaluation's own messages, rewritten in 16 KiB chunks (an eval file is one 1 MiB chunk)
    full = tmp_path / "small_chunks.mcap"
    with McapLog(full, chunk_size=16384) as out:
        with open(run / "eval.mcap", "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
                out.write(channel.topic, schema.name, json.loads(message.data), message.log_time)
    data = full.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    log = read_mcap(cut)
    assert not log.complete and "recovered" in log.note
    assert is_complete(full) and not is_complete(cut)  # told from the index alone
    assert 0 < log.message_count < results.mcap_messages
    first = read_mcap(full).messages["/env0/step"]
    assert log.messages["/env0/step"] == first[: len(log.messages["/env0/step"])]  # a clean prefix


def test_a_log_read_for_its_clips_holds_the_envs_shown_alone_and_its_clip_is_the_whole_logs(tmp_path, evaluated):
    from analysis.render.animation import read_clip, read_for_clips
    from gait_sweep.logs.mcap_log import envs_at

    run, _, _ = evaluated
    whole, part = read_mcap(run / "eval.mcap"), read_for_clips(run / "eval.mcap", [(1.0, None), (0.0, None)])
    assert envs_at(whole, 1.0) == [0, 1] and envs_at(whole, 0.0) == [2, 3] and envs_at(whole, 2.0) == []
    assert set(part.messages) == {"/env0/episode", "/env0/step", "/env2/episode", "/env2/step"}  # no /tf
    assert part.metadata == whole.metadata and all(part.messages[t] == whole.messages[t] for t in part.messages)
    cut = tmp_path / "cut.mcap"  # no summary: read as a stream, the same topics kept
    cut.write_bytes((run / "eval.mcap").read_bytes()[:-4096])
    assert set(read_for_clips(cut, [(1.0, None)]).messages) <= {"/env0/episode", "/env0/step"}
    a, b = read_clip(whole, 1.0, clip_s=0.5), read_clip(read_for_clips(run / "eval.mcap", [(1.0, None)]), 1.0, clip_s=0.5)
    assert a.links and not b.links
    assert np.array_equal(a.qpos, b.qpos) and np.array_equal(a.contact, b.contact) and a.named == b.named


def test_a_log_is_decoded_once_while_recent_and_never_every_jobs_at_once(tmp_path, evaluated):
    import shutil

    from analysis.load.sweep import Job, _decoded

    jobs = []
    for k in range(3):
        (tmp_path / f"job{k}").mkdir()
        shutil.copyfile(evaluated[0] / "eval.mcap", tmp_path / f"job{k}" / "eval.mcap")
        jobs.append(Job(dir=tmp_path / f"job{k}", overrides={}, config=None))
    _decoded.cache_clear()
    first = jobs[0].log
    assert jobs[0].log is first and first.complete  # decoded once while it is recent
    for job in jobs[1:]:
        assert job.log.message_count == first.message_count
    assert _decoded.cache_info().currsize == 2 and jobs[0].log is not first  # the oldest let go, read again


def test_a_failed_block_leaves_a_finished_part_file(tmp_path):
    path = tmp_path / "failed.mcap"
    with pytest.raises(RuntimeError):
        with McapLog(path) as log:
            log.write("/env0/step", "gait_sweep.Step", {"step": 1}, 0)
            raise RuntimeError("training blew up")
    assert not path.exists()
    log = read_mcap(path.with_name(path.name + PART_SUFFIX))
    assert log.complete and log.topic("/env0/step") == [{"step": 1}]


@pytest.mark.parametrize("name", ["eval.mcap", "train.mcap"])
def test_every_foxglove_message_of_a_run_validates_and_hangs_off_a_published_frame(evaluated, name):
    import jsonschema

    from gait_sweep.logs.scene import published_schema

    run, _, _ = evaluated
    log = read_mcap(run / name)
    tf = log.topic("/tf")
    frames = {m["child_frame_id"] for m in tf} | {m["parent_frame_id"] for m in tf}
    checked = 0
    for topic, schema_name in log.schemas.items():
        if not schema_name.startswith("foxglove."):
            continue
        schema = published_schema(schema_name)
        check = jsonschema.validators.validator_for(schema)(schema)
        for msg in log.topic(topic):
            check.validate(msg)
            checked += 1
            for e in msg.get("entities", []):
                assert e["frame_id"] in frames, (topic, e["id"])
    assert checked > len(tf)  # the transforms and the scene updates
