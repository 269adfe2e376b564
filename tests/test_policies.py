"""analysis.policies on hand-made episode tables: cells, falls and every target rule."""

from __future__ import annotations

import pandas as pd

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
    speed = v["speed at 1 and 2 m/s (cells that ran)"]
    assert not speed.met and "1.20 m/s" in speed.measured
    fewer = pd.DataFrame([_ep("soft", "trot", 0, 1.0, 0.9), _ep("soft", "trot", 1, 1.0, 0.9, success=False)])
    v = {x.name: x for x in P.targets(per_gait, fewer)}
    assert not v["cells run, soft"].met and v["cells run, soft"].measured == "1/2"
