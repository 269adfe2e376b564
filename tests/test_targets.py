"""The quality targets on hand-made episode tables: each check passes, fails with its shortfall
named, or says there is nothing to judge."""

from __future__ import annotations

import pandas as pd

from analysis.compute.targets import Targets, check_all, check_setting
from analysis.load.sweep import Setting
from analysis.render.targets import render_markdown

SOFT = Setting("soft", "pd")


def episodes(rows) -> pd.DataFrame:
    """rows: (mode, gait, seed, vx, success, speed, match)."""
    return pd.DataFrame([dict(mode=m, action="pd", gait=g, seed=s, vx_cmd=v, success=ok, mean_forward_speed=sp,
                              gait_match=gm) for m, g, s, v, ok, sp, gm in rows])


def by_name(checks):
    return {c.name: c for c in checks}


def test_a_grid_that_meets_every_target():
    rows = [("soft", g, s, v, True, v * 1.02, 0.9) for g in ("trot", "canter") for s in (0, 1) for v in (1.0, 2.0, 3.0)]
    c = by_name(check_setting(episodes(rows), SOFT))
    assert c["gait"].passed and c["success"].passed and c["speed"].passed
    assert c["success"].measured == "12/12 (100%)"


def test_each_shortfall_is_named_with_its_size():
    rows = [("soft", "trot", 0, 1.0, True, 1.0, 0.85), ("soft", "trot", 1, 1.0, True, 1.0, 0.74),
            ("soft", "canter", 0, 1.0, True, 1.0, 0.71), ("soft", "canter", 0, 2.0, True, 1.7, 0.6),
            ("soft", "canter", 0, 3.0, False, 1.0, 0.2), ("soft", "trot", 0, 3.0, False, 0.5, 0.1)]
    c = by_name(check_setting(episodes(rows), SOFT))
    assert not c["gait"].passed and c["gait"].shortfall == "trot s1 0.74 < 0.80 (by 0.06)"  # canter 0.71 >= 0.70
    assert not c["success"].passed and c["success"].measured == "4/6 (67%)" and "13 points short" in c["success"].shortfall
    assert not c["speed"].passed and c["speed"].shortfall == "canter s0 at 2: 1.70 m/s"  # 15% slow; 3 m/s not judged


def test_hard_constraints_use_their_own_share_and_the_same_gait_check():
    rows = [("hard", "pace", 0, v, v != 3.0, v, 0.1) for v in (1.0, 2.0, 3.0)]
    c = by_name(check_setting(episodes(rows), Setting("hard", "pd")))
    assert c["success"].passed  # 2/3 = 67% >= 60%
    assert not c["gait"].passed and c["gait"].shortfall == "pace s0 0.10 < 0.80 (by 0.70)"
    assert not by_name(check_setting(episodes(rows), Setting("hard", "pd"), Targets(hard_success=0.7)))["success"].passed


def test_nothing_to_judge_is_not_a_pass():
    rows = [("soft", "none", 0, 3.0, False, 0.2, 0.0)]
    c = by_name(check_setting(episodes(rows), SOFT))
    assert c["gait"].passed is None and c["speed"].passed is None and c["success"].passed is False
    md = render_markdown(check_all(episodes(rows)))
    assert "| soft | PD-target actions | gait |" in md and "n/a" in md


def test_a_gait_sets_rows_are_judged_in_their_own_setting():
    """One policy for all gaits: its members' rows are checked apart from the per-gait policies'."""
    rows = [("soft", g, 0, 1.0, True, 1.0, m) for g, m in (("trot", 0.85), ("pace", 0.05))]
    df = episodes(rows)
    set_rows = df.assign(action="pd_set")
    checks = check_all(pd.concat([df, set_rows]))
    by_setting = {(c.setting.action, c.name): c for c in checks}
    assert not by_setting[("pd_set", "gait")].passed and "pace s0 0.05 < 0.80" in by_setting[("pd_set", "gait")].shortfall
    assert "one policy for all gaits" in render_markdown(checks)


def test_a_torque_grid_is_judged_by_its_own_targets():
    """Torque output: every reference row at 0.70 under soft constraints only, and 3 m/s within 15%."""
    rows = [("soft", "trot", 0, 1.0, True, 1.0, 0.72), ("soft", "trot", 0, 2.0, True, 1.85, 0.7),
            ("soft", "trot", 0, 3.0, True, 2.6, 0.6), ("soft", "trot", 1, 3.0, True, 2.5, 0.6),
            ("hard", "pace", 0, 1.0, True, 1.0, 0.3)]
    df = episodes(rows).assign(action="torque")
    by_setting = {(c.setting.mode, c.name): c for c in check_all(df)}
    assert by_setting[("soft", "gait")].passed  # 0.72 >= 0.70, where PD targets need 0.80 for a trot
    assert by_setting[("soft", "gait")].required == ">= 0.70 (every reference row) at 1 m/s, every seed"
    assert ("hard", "gait") not in by_setting  # the torque targets judge the match under soft constraints
    speed = by_setting[("soft", "speed")]
    assert speed.required == "within 10% of the command at 1, 2 m/s and 15% at 3 m/s (cells that ran)"
    assert not speed.passed and speed.shortfall == "trot s1 at 3: 2.50 m/s"  # 16.7% slow; 2.60 (13%) passes
    pd_checks = by_name(check_setting(episodes(rows), SOFT))
    assert not pd_checks["gait"].passed and pd_checks["speed"].passed  # PD: 0.72 < 0.80; 3 m/s not judged
