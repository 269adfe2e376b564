from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.compute.levers import GaitTargets, seed_rows, seed_verdicts
from analysis.render.levers import seed_table, verdict_table


def _episodes() -> pd.DataFrame:
    """Two seeds of a half bound: seed 0 runs it (one 3 m/s episode of two falls, and 3 m/s is 20% slow),
    seed 1 trots."""
    rows = []
    for seed, runs, match in ((0, "half_bound", 0.8), (1, "trot", 0.1)):
        for vx in (1.0, 2.0, 3.0):
            for ep in range(2):
                fell = seed == 0 and vx == 3.0 and ep == 1
                speed = 2.4 if seed == 0 and vx == 3.0 else vx * 0.95
                rows.append(dict(lever="x", mode="soft", gait="half_bound", seed=seed, vx_cmd=vx, episode=ep,
                                 success=not fell, cot=None if fell else 1.0 + ep, gait_match=match + 0.02 * ep,
                                 runs_gait=runs, mean_forward_speed=speed))
    return pd.DataFrame(rows)


def test_a_lever_row_holds_each_commands_numbers_over_its_episodes():
    rows = seed_rows(_episodes())
    r = rows[(rows["seed"] == 0) & (rows["vx_cmd"] == 3.0)].iloc[0]
    assert (r["episodes"], r["ran"], r["cot_n"]) == (2, 1, 1)
    assert r["cot"] == 1.0 and r["gait_match"] == pytest.approx(0.81) and r["runs_gait"] == "half_bound"
    assert r["speed"] == 2.4 and r["speed_error"] == pytest.approx(0.2)
    one = rows[(rows["seed"] == 1) & (rows["vx_cmd"] == 1.0)].iloc[0]
    assert one["cot"] == 1.5 and one["speed_error"] == pytest.approx(0.05) and one["runs_gait"] == "trot"


def test_each_seed_is_judged_on_every_gait_target_and_the_misses_named():
    v = seed_verdicts(seed_rows(_episodes())).set_index("seed")
    assert v.loc[0, ["match", "named", "ran"]].tolist() == [True, True, False]  # 5 of 6 episodes ran: < 90%
    assert not v.loc[0, "speed"] and "speed off at 3 m/s 20%" in v.loc[0, "misses"]
    assert not v.loc[1, "match"] and not v.loc[1, "named"] and v.loc[1, "ran"] and v.loc[1, "speed"]
    assert "match 0.11 < 0.75" in v.loc[1, "misses"] and "named 0/3" in v.loc[1, "misses"]
    lenient = seed_verdicts(seed_rows(_episodes()), GaitTargets(ran_share=0.8, speed_tolerances=((3.0, 0.25),)))
    assert bool(lenient.set_index("seed").loc[0, "met"])
    assert not np.any(lenient.set_index("seed").loc[1, ["match", "named"]].to_numpy(bool))


def test_the_row_without_reference_is_judged_on_its_cells_and_speed_alone():
    eps = _episodes().assign(gait="none", gait_match=0.0)
    v = seed_verdicts(seed_rows(eps)).set_index("seed")
    assert v.loc[1, "match"] is None and v.loc[1, "named"] is None and bool(v.loc[1, "met"])
    assert v.loc[1, "misses"] == "" and "speed off at 3 m/s 20%" in v.loc[0, "misses"]
    rows = seed_rows(eps)
    table = "\n".join(seed_table(rows, seed_verdicts(rows)) + verdict_table(seed_verdicts(rows)))
    assert "| x | none | 1 | no reference (trot); ran 2/2; 0.95 m/s, CoT 1.50 |" in table
    assert "| x | none | 2 | n/a | n/a | 1/2 | 1/2 | 1/2 |" in table


def test_the_levers_command_tabulates_a_reports_episodes_and_refuses_an_empty_choice(tmp_path, capsys):
    from analysis.levers import main

    csv = tmp_path / "episodes.csv"
    eps = _episodes().drop(columns="lever").assign(action="torque", job="j", command="{1, 0, 0}", aborted=False,
                                                   abort_reason=None, abort_time_s=None, flag="")
    eps.to_csv(csv, index=False)
    assert main([f"mine={csv}", "--out", str(tmp_path / "t.md")]) == 0
    text = (tmp_path / "t.md").read_text()
    assert "| mine | half bound | 0 | 0.81 (half bound); ran 2/2; 0.95 m/s, CoT 1.50 |" in text
    assert "| mine | half bound | 2 | 1/2 | 1/2 | 1/2 | 1/2 | 0/2 |" in text
    # a report from before the physics step's contacts were kept: its names are the policy step's, said so
    assert "The named gaits come from the foot contacts at the policy step (evaluations written before" in text
    assert (tmp_path / "t.csv").is_file()
    capsys.readouterr()
    assert main([str(csv), "--gaits", "trot"]) == 2
    assert capsys.readouterr().err == f"error: {csv}: no evaluated episode of the gaits and mode asked for\n"
    assert main([f"x={tmp_path / 'nowhere'}"]) == 2  # one line naming the source, no traceback
    assert "nowhere: no such directory" in capsys.readouterr().err


def test_a_lever_keeps_a_gait_when_no_seed_falls_below_the_baselines_lowest():
    from analysis.compute.levers import regressions

    rows = []
    for lever, matches in (("grid", (0.86, 0.91, 0.74)), ("lever", (0.80, 0.70, 0.95))):
        for seed, m in enumerate(matches):
            for vx in (1.0, 2.0):
                rows.append(dict(lever=lever, gait="trot", seed=seed, vx_cmd=vx, episodes=1, ran=1, gait_match=m,
                                 runs_gait="trot", speed=vx, speed_error=0.0, cot=1.0, cot_n=1))
    rows.append(dict(lever="lever", gait="half_bound", seed=0, vx_cmd=1.0, episodes=1, ran=1, gait_match=0.8,
                     runs_gait="half_bound", speed=1.0, speed_error=0.0, cot=1.0, cot_n=1))
    reg = regressions(pd.DataFrame(rows), "grid").set_index("seed")
    assert list(reg["gait"]) == ["trot"] * 3  # the half bound has no baseline: not judged
    assert reg["baseline_low"].tolist() == [0.74] * 3 and reg.loc[1, "baseline_same_seed"] == 0.91
    assert reg["kept"].tolist() == [True, False, True]  # 0.70 < 0.74
    from analysis.render.levers import regression_table

    table = "\n".join(regression_table(reg.reset_index(), "grid", 1.0))
    assert "| 0.700 | 0.910 | 0.740 | **no** (0.040 short) |" in table and table.count("| yes |") == 2


def test_the_levers_command_names_an_unknown_baseline(tmp_path, capsys):
    from analysis.levers import main

    df = _episodes().drop(columns="lever").assign(action="torque", job="j", command="{1, 0, 0}", aborted=False,
                                                  abort_reason=None, abort_time_s=None, time_s=10.0, distance_m=10.0,
                                                  energy_j=100.0, source="eval.json", flag=None)
    csv = tmp_path / "episodes.csv"
    df.to_csv(csv, index=False)
    assert main([f"x={csv}", "--baseline", "grid"]) == 2
    assert "--baseline: no lever labelled 'grid' (the levers: x)" in capsys.readouterr().err


def test_the_table_says_how_finely_each_jobs_footfalls_were_sampled():
    from analysis.compute.levers import footfall_sampling
    from analysis.render.levers import sampling_note

    eps = pd.DataFrame({"job": ["a", "a", "b", "c"], "footfall_sample_s": [0.001, 0.001, np.nan, 0.001]})
    assert footfall_sampling(eps) == {0.001: ["a", "c"], None: ["b"]}
    assert sampling_note(footfall_sampling(eps)) == (
        "The named gaits come from the foot contacts every 1 ms in 2 of 3 jobs; at the policy step (evaluations "
        "written before the physics step's were kept) in 1 of 3 jobs.")
    assert sampling_note({0.001: ["a", "b"]}) == "The named gaits come from the foot contacts every 1 ms, in all 2 jobs."
