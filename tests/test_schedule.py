"""Gait changes within an episode (`gait-sweep schedule`): the schedule's parsing and commands, the
transition measures on hand-made traces, the env's gait switch, and real runs of committed policies."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from gait_sweep.config import ConfigError
from gait_sweep.run.schedule import Schedule, cycle_period, first_cycle, main, speed_dip

REPO = Path(__file__).resolve().parents[1]
TROT = REPO / "docs" / "results" / "convergence" / "policies" / "trot_100hz_s1"


def test_a_schedule_gives_each_step_its_entry_and_command():
    s = Schedule.parse("0:trot:1, 0.1:pace:2-3", duration_s=0.2)
    idx, vx = s.commands(dt=0.02)
    assert idx.tolist() == [0] * 5 + [1] * 5
    assert vx[:5].tolist() == [1.0] * 5
    np.testing.assert_allclose(vx[5:], [2.0, 2.2, 2.4, 2.6, 2.8])  # ramped toward 3 at the end (0.2 s)
    assert Schedule.parse("0:trot:1").duration_s == 5.0  # the last entry's start + 5 s


@pytest.mark.parametrize("text, duration, message", [
    ("0:trot", None, "schedule entry 1 '0:trot': expected START_S:GAIT:VX"),
    ("1:trot:1", None, "schedule entry 1: starts at 1 s; the first entry starts at 0"),
    ("0:trot:1, 2:pace:1, 2:trot:1", None, "schedule entry 3: starts at 2 s, not after entry 2"),
    ("0:trot:1, 4:pace:1", 3.0, "--duration 3: the last entry starts at 4 s"),
])
def test_a_bad_schedule_is_refused_naming_its_entry(text, duration, message):
    with pytest.raises(ConfigError) as err:
        Schedule.parse(text, duration)
    assert str(err.value).startswith(message)


def test_transition_measures_on_hand_made_traces():
    # a 4-set gait: the tracker passes its 4th set at step 6
    assert first_cycle(np.array([0, 0, 1, 1, 2, 3, 4, 4, 5]), 4) == 6
    assert first_cycle(np.array([0, 1, 2, 2]), 4) is None
    # 2 sets, one set every 5 steps: a full cycle every 10 steps of 0.02 s
    assert cycle_period(np.arange(60) // 5, 2, 0.02) == pytest.approx(0.2)
    assert cycle_period(np.arange(20) // 5, 2, 0.02) is None  # too few cycles to time
    # 1 m/s, then 0.5 m/s for 0.5 s (25 steps): the dip is 0.5 m/s below the slower command
    vx = np.ones(100)
    vx[30:55] = 0.5
    assert speed_dip(vx, 1.0, 0.02) == pytest.approx(0.5)
    assert speed_dip(vx, 0.4, 0.02) == 0.0


def test_the_env_switches_gait_with_its_tracker_restarted(compose):
    from gait_sweep.sim.env import GaitEnv
    from gait_sweep.sim.observations import layout

    cfg = compose(["train=smoke", "gait=all", "gait.gaits=[trot,pace]"])
    env = GaitEnv(cfg, 2)
    env.gait.pin(np.zeros(2, dtype=np.int64))
    env.reset()
    for _ in range(5):
        env.step(torch.zeros(2, 12))
    env.set_gaits(np.ones(2, dtype=np.int64))
    assert env.gait.member.tolist() == [1, 1] and env.gait.advances.tolist() == [0, 0]
    slot = env.get_observations()["policy"][:, layout(cfg)["gait_reference"]].numpy()
    first_pace = [1.0 if leg in cfg.gait.members[1].sequence[0] else 0.0 for leg in ("LF", "RF", "LH", "RH")]
    assert slot[:, :4].tolist() == [first_pace, first_pace]
    env.close()


def test_a_gait_the_policy_does_not_run_is_refused(tmp_path, capsys):
    assert main([str(TROT), "0:trot:1, 2:pace:1", "--out", str(tmp_path / "s.json")]) == 2
    assert capsys.readouterr().err.strip() == "error: schedule entry 2: gait 'pace' is not one this policy runs (trot)"
    assert not (tmp_path / "s.json").exists()


@pytest.mark.slow
def test_a_committed_policy_runs_a_speed_schedule(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main([str(TROT), "0:trot:1, 3:trot:2", "--duration", "5", "--episodes", "2", "--out", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["episodes"] == 2 and r["survived"] == 2 and r["transitions"] == []
    first, second = r["segments"]
    assert first["command"] == [1.0, 1.0] and second["command"] == [2.0, 2.0]
    assert abs(first["mean_forward_speed"] - 1.0) < 0.15 and abs(second["mean_forward_speed"] - 2.0) < 0.3
    assert first["named"] == {"trot": 2}
    assert all(c is not None and 0.2 < c < 1.5 for c in r["cot"]["signed"])


@pytest.mark.slow
def test_a_gait_set_policy_changes_gait_mid_episode(tmp_path):
    from gait_sweep.config import compose_config
    from gait_sweep.run.schedule import run_schedule
    from gait_sweep.run.train import train

    cfg = compose_config(["train=smoke", "gait=all", "gait.gaits=[trot,pace]", "eval.num_envs=2"])
    train(cfg, tmp_path / "run")
    r = run_schedule(cfg, tmp_path / "run" / "model_1.pt", Schedule.parse("0:trot:1, 0.2:pace:1", 0.4))
    assert [s.gait for s in r.segments] == ["trot", "pace"]
    (t,) = r.transitions
    assert (t.from_gait, t.to_gait, t.at_s, t.episodes) == ("trot", "pace", 0.2, r.segments[0].alive)
    assert 0 <= t.success <= 2 and t.speed_dip_mps >= 0.0


def _curve(points):
    """A hand-made speed_curves.csv table: (gait, vx, cot) points, all usable."""
    import pandas as pd

    return pd.DataFrame([{"mode": "soft", "action": "torque", "gait": g, "vx_cmd": v, "cot_mean": c, "cot_se": 0.01,
                          "low_match": False, "off_speed": False} for g, v, c in points])


def test_the_cheapest_gaits_bands_switch_midway_between_swept_speeds():
    from studies.cheapest_ramp import bands, ramp_schedule

    curve = _curve([("trot", 1.0, 0.5), ("pace", 1.0, 0.6), ("trot", 2.0, 0.7), ("pace", 2.0, 0.6),
                    ("trot", 3.0, 0.9), ("pace", 3.0, 0.8), ("canter", 1.0, 0.1)])
    assert bands(curve, ["trot", "pace"]) == [(0.0, "trot"), (1.5, "pace")]  # canter is not the policy's
    s = ramp_schedule(bands(curve, ["trot", "pace"]), 0.5, 3.0, 10.0)
    assert [(e.start_s, e.gait, e.vx, e.vx_end) for e in s.entries] == [(0.0, "trot", 0.5, 1.5), (4.0, "pace", 1.5, 3.0)]
    _, vx = s.commands(0.02)
    assert vx[0] == 0.5 and vx[200] == pytest.approx(1.5) and vx[-1] == pytest.approx(3.0, abs=0.01)
    with pytest.raises(ConfigError, match="no usable point of the gaits bound"):
        bands(curve, ["bound"])


@pytest.mark.slow
def test_the_cheapest_ramp_runs_against_each_gait_alone(tmp_path):
    from gait_sweep.config import compose_config
    from gait_sweep.policy.export import export_policy
    from gait_sweep.run.train import train
    from studies.cheapest_ramp import main as ramp_main

    cfg = compose_config(["train=smoke", "gait=all", "gait.gaits=[trot,pace]"])
    train(cfg, tmp_path / "run")
    export_policy(cfg, tmp_path / "run" / "model_1.pt", tmp_path / "run" / "export")
    _curve([("trot", 0.5, 0.5), ("pace", 0.5, 0.6), ("trot", 1.0, 0.7), ("pace", 1.0, 0.6)]).to_csv(
        tmp_path / "curves.csv", index=False)
    out = tmp_path / "ramp"
    assert ramp_main([str(tmp_path / "run" / "export"), "--curves", str(tmp_path / "curves.csv"), "--out", str(out),
                      "--from", "0.5", "--to", "1", "--duration", "2", "--setting", "soft,torque"]) == 0
    runs = json.loads((out / "ramp.json").read_text())
    assert list(runs) == ["cheapest", "trot", "pace"]
    assert runs["cheapest"]["schedule"] == "0:trot:0.5-0.75, 1:pace:0.75-1"
    assert len(runs["trot"]["windows"]) == 2  # 1 s windows of the 2 s ramp
    table = (out / "ramp.md").read_text()
    assert "| cheapest | 0:trot:0.5-0.75, 1:pace:0.75-1 |" in table
    assert (out / "ramp.png").stat().st_size > 0
