"""analysis.policies on hand-made episode tables: cells, falls and every target rule."""

from __future__ import annotations

import pandas as pd
import pytest

from analysis.compute import policies as P
from analysis.render.policies import cell_text


def _ep(mode, gait, seed, vx, match, success=True, speed=None, cot=0.5, abort_time=None):
    return {"mode": mode, "action": "pd", "gait": gait, "seed": seed, "vx_cmd": vx, "gait_match": match,
            "success": success, "aborted": not success, "mean_forward_speed": vx if speed is None else speed,
            "cot": cot if success else 1.9, "abort_time_s": abort_time}


def test_cells_count_falls_apart_from_the_10_s_runs():
    cell = pd.DataFrame([_ep("soft", "trot", 0, 3.0, 0.7, cot=0.6), _ep("soft", "trot", 1, 3.0, 0.7, cot=0.8),
                         _ep("soft", "trot", 2, 3.0, 0.2, success=False, abort_time=0.4)])
    t = cell_text(P.cell_summary(cell))
    assert t["ran"] == "2/3" and t["cot"].startswith("0.70 ± 0.14") and "fell: s2 0.40 s" in t["cot"]
    assert t["match"] == "s0 0.70, s1 0.70, s2 0.20"


def test_targets_pass_within_the_margin_or_above_the_floor_and_fail_otherwise():
    per_gait = pd.DataFrame([_ep("soft", "trot", s, 1.0, 0.9) for s in range(3)]
                            + [_ep("soft", "pace", s, 1.0, 0.7) for s in range(3)])
    good = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.86), _ep("soft", "pace", 0, 1.0, 0.81)])
    v = {x.name.split(",")[0]: x for x in P.targets(per_gait, good)}
    assert v["gait match at 1 m/s"].met  # trot within 0.05 of 0.9; pace above 0.8
    bad = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.84), _ep("soft", "pace", 0, 1.0, 0.6, speed=1.2)])
    v = {x.name.split(",")[0]: x for x in P.targets(per_gait, bad)}
    assert not v["gait match at 1 m/s"].met and "pace s0 0.600 < 0.650" in v["gait match at 1 m/s"].measured
    speed = v["speed at 1 and 2 m/s (episodes that ran)"]
    assert not speed.met and "1.20 m/s" in speed.measured
    dip = pd.DataFrame([_ep("soft", "pace", 0, 1.0, m) for m in (0.62, 0.70)])  # one episode below 0.65
    v = {x.name.split(",")[0]: x for x in P.targets(per_gait, dip)}
    assert v["gait match at 1 m/s"].met  # the seed's mean, 0.66, is within 0.05 of 0.7
    dip = pd.DataFrame([_ep("soft", "pace", 0, 1.0, m) for m in (0.60, 0.68)])
    v = {x.name.split(",")[0]: x for x in P.targets(per_gait, dip)}
    assert not v["gait match at 1 m/s"].met and v["gait match at 1 m/s"].measured == "pace s0 0.640 < 0.650"
    fewer = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9), _ep("soft", "trot", 1, 1.0, 0.9, success=False)])
    v = {x.name: x for x in P.targets(per_gait, fewer)}
    assert not v["cells run, soft"].met and v["cells run, soft"].measured == "1/2"


def test_a_student_seed_is_held_against_its_own_teacher_when_the_pairing_is_known():
    # teachers of one gait: seed 0 matches 0.9, seed 1 0.6; their mean 0.75
    per_gait = pd.DataFrame([_ep("soft", "canter", 0, 1.0, 0.9), _ep("soft", "canter", 1, 1.0, 0.6)])
    student = pd.DataFrame([_ep("soft", "canter", 0, 1.0, 0.86), _ep("soft", "canter", 1, 1.0, 0.58)])
    by_row = {x.name.split(",")[0]: x for x in P.targets(per_gait, student)}["gait match at 1 m/s"]
    assert not by_row.met and by_row.measured == "canter s1 0.580 < 0.700"  # the row's mean 0.75 - 0.05
    own = {x.name.split(",")[0]: x for x in P.targets(per_gait, student, {("canter", 0): 0, ("canter", 1): 1})}
    assert own["gait match at 1 m/s"].met and "its own teacher's" in own["gait match at 1 m/s"].required
    crossed = {x.name.split(",")[0]: x for x in P.targets(per_gait, student, {("canter", 0): 1, ("canter", 1): 0})}
    assert crossed["gait match at 1 m/s"].measured == "canter s1 0.580 < 0.800"  # taught by the 0.9 seed: the floor


def test_a_cell_off_the_speed_target_is_named_once_with_its_episodes():
    per_gait = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9)])
    slow = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9, speed=v) for v in (0.85, 0.81, 0.95)]
                        + [_ep("soft", "trot", 1, 2.0, 0.9, speed=1.7)])
    speed = {x.name: x for x in P.targets(per_gait, slow)}["speed at 1 and 2 m/s (episodes that ran)"]
    assert not speed.met and speed.measured == ("worst 19.0% over 4 episodes; soft trot s0 at 1 m/s: 2 of 3 episodes, "
                                                "the worst 0.81 m/s; soft trot s1 at 2 m/s: 1 of 1 episodes, the worst "
                                                "1.70 m/s")


def test_cot_must_lie_within_the_per_gait_cells_seed_spread():
    per_gait = pd.DataFrame([_ep("soft", "trot", s, 1.0, 0.9, cot=c) for s, c in enumerate((0.50, 0.60, 0.55))])
    inside = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9, cot=0.52), _ep("soft", "trot", 1, 1.0, 0.9, cot=0.58)])
    assert P.spread(per_gait) == (0.50, 0.60)
    assert P.cot_within_spread(per_gait, inside).met  # seeds' mean 0.55
    outside = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9, cot=0.65)])
    v = P.cot_within_spread(per_gait, outside)
    assert not v.met and v.measured == "soft trot 1 m/s 0.650 outside [0.500, 0.600]"
    # one teacher seed: its episodes' 95% interval (mean 0.5, sd 0.1155 over 4 episodes, standard error
    # 0.0577, t(3) = 3.1824: +-0.1837)
    one_seed = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9, cot=c) for c in (0.4, 0.6, 0.4, 0.6)])
    low, high = P.spread(one_seed)
    assert low == pytest.approx(0.5 - 0.18374, abs=1e-4) and high == pytest.approx(0.5 + 0.18374, abs=1e-4)


def test_a_distilled_run_is_compared_with_its_own_teachers(tmp_path):
    import json
    import shutil
    from pathlib import Path

    from analysis.load.sweep import teachers_of

    repo = Path(__file__).resolve().parents[1]
    trot = repo / "docs" / "results" / "convergence" / "policies" / "trot_100hz_s1"
    run = tmp_path / "run"
    shutil.copytree(trot, run)  # a stand-in for the student's folder: its config and eval.json
    (run / ".hydra").mkdir()
    side = json.loads((trot / "policy.json").read_text())
    (run / ".hydra" / "config.yaml").write_text(json.dumps(side["config"]))
    shutil.copy(trot / "eval.json", run / "eval.json")
    (run / "teachers.json").write_text(json.dumps({"trot": {"sidecar": str(trot / "policy.json")}}))
    sweep = teachers_of(run)
    (job,) = sweep.jobs
    assert job.config.gait.name == "trot" and job.eval is not None and job.dir == trot
    (tmp_path / "plain").mkdir()
    shutil.copytree(run / ".hydra", tmp_path / "plain" / ".hydra")
    with pytest.raises(Exception, match="no teachers.json"):
        teachers_of(tmp_path / "plain")


def test_a_missing_or_untaught_run_is_one_line_and_writes_nothing(tmp_path, capsys):
    from analysis.policies import main

    out = tmp_path / "comparison.md"
    assert main(["--teachers", str(tmp_path / "gone"), "--out", str(out)]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'gone'}: no such directory\n"
    assert main([str(tmp_path / "gone"), str(tmp_path / "also_gone"), "--out", str(out)]) == 2
    assert capsys.readouterr().err.count("\n") == 1 and not out.exists()
