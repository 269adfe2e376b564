"""One policy for several gaits (gait=all): a smoke training end to end, its evaluation on every
member, a gait it never trained on, and the analysis keeping it apart from per-gait policies."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from analysis.load.sweep import load_sweep
from gait_sweep.config import CONF_DIR, load_gait

REPO = Path(__file__).resolve().parent.parent
MEMBERS = load_gait(CONF_DIR / "gait" / "all.yaml").gaits


@pytest.mark.slow
def test_gait_set_trains_evaluates_every_member_and_a_held_out_gait(tmp_path):
    out = tmp_path / "sweep" / "all_gaits"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "gait=all", "train=smoke", "train.num_envs=24",
                        "eval.duration_s=0.4", f"hydra.run.dir={out}"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    ev = json.loads((out / "eval.json").read_text())
    assert ev["gait"] == "all"
    assert [c["gait"] for c in ev["commands"]] == [g for g in MEMBERS for _ in range(3)]  # every member, 3 commands
    assert all((c.get("gait_match") is None) == (c["gait"] == "none") for c in ev["commands"])
    # the run's record holds the members' sequences: re-evaluation needs no conf files
    record = (out / ".hydra" / "config.yaml").read_text()
    assert "members:" in record and "- RH" in record
    # per-gait training metrics in TensorBoard
    ea = EventAccumulator(str(out))
    ea.Reload()
    tags = ea.Tags()["scalars"]
    assert any(t.startswith("Gait/trot/") for t in tags) and any(t.startswith("Gait/none/") for t in tags)

    # a gait no training used, from a user's --config-dir: written beside eval.json, never over it
    before = (out / "eval.json").read_bytes()
    r2 = subprocess.run([sys.executable, "-m", "gait_sweep.run.evaluate", str(out), "gait=bound",
                         "--config-dir", str(REPO / "examples"), "--no-mcap", "--duration", "0.3"],
                        cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r2.returncode == 0, r2.stderr[-3000:]
    held = json.loads((out / "eval_0.3s_gait_bound.json").read_text())
    assert {c["gait"] for c in held["commands"]} == {"bound"} and (out / "eval.json").read_bytes() == before
    r3 = subprocess.run([sys.executable, "-m", "gait_sweep.run.evaluate", str(out), "gait=gallop_x"],
                        cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r3.returncode == 2 and "gait=gallop_x: no gait file gallop_x.yaml" in r3.stderr

    # the analysis: one table row per member, labelled as one policy, never mixed with per-gait runs
    sweep = load_sweep(tmp_path / "sweep")
    job = sweep.jobs[0]
    assert job.is_gait_set and job.gaits == list(MEMBERS) and job.action == "pd_set"
    from analysis.load.results import episodes

    df = episodes(sweep)
    assert sorted(set(df["gait"])) == sorted(MEMBERS) and set(df["action"]) == {"pd_set"}
    r4 = subprocess.run([sys.executable, "-m", "analysis", str(tmp_path / "sweep")], cwd=tmp_path,
                        capture_output=True, text=True, timeout=300)
    assert r4.returncode == 0, r4.stderr[-3000:]
    tables = (tmp_path / "sweep" / "report" / "tables.md").read_text()
    assert "one policy for all gaits" in tables and "| Rotary gallop |" in tables and "| all |" not in tables
    report = tmp_path / "sweep" / "report"
    for gait in MEMBERS:  # Figure 2 and the animation, one per member, from the one job's eval.mcap
        assert (report / f"gait_soft_pd_set_{gait}_s0.png").is_file(), gait
        assert (report / f"anim_soft_pd_set_{gait}_s0_1ms.gif").is_file(), gait
