"""Tables 2-3 three ways (analysis.three_way) on hand-made episodes: the cells, the share of the gap,
every seed, and inputs that cannot stand on their side refused with the file named."""

from __future__ import annotations

import pandas as pd
import pytest

from analysis.compute.three_way import MIN_GAP, cells, gap_share
from analysis.render.three_way import render, seeds_text
from analysis.three_way import ThreeWayError, load_side, main


def episode(action, mode, gait, seed, vx, cot, success=True, abort_time=None):
    return {"mode": mode, "action": action, "gait": gait, "seed": seed, "job": f"{gait}-{seed}",
            "command": f"{{{vx:g}, 0, 0}}", "vx_cmd": vx, "episode": 0, "success": success, "aborted": not success,
            "abort_reason": "" if success else "height", "abort_time_s": abort_time, "time_s": 10.0 if success else abort_time,
            "mean_forward_speed": vx, "distance_m": 10 * vx, "energy_j": 1.0, "cot": cot if success else None,
            "gait_match": 0.8, "runs_gait": gait, "source": "eval.json", "flag": ""}


def test_the_share_of_the_gap_is_torque_minus_pd_over_paper_minus_pd():
    assert gap_share(1.41, 1.21, 0.45) == pytest.approx((1.21 - 0.45) / (1.41 - 0.45))
    assert gap_share(1.41, 0.45, 0.45) == 0.0 and gap_share(1.41, 1.41, 0.45) == 1.0
    assert gap_share(1.41, 1.9, 0.45) > 1.0  # torque output above the paper
    assert gap_share(1.41, None, 0.45) is None and gap_share(None, 1.0, 0.45) is None
    assert gap_share(1.0, 1.2, 1.0 - MIN_GAP / 2) is None  # no gap worth sharing


def test_cells_average_the_full_length_runs_and_name_every_seed():
    pd_side = pd.DataFrame([episode("pd", "soft", "trot", s, 1.0, c) for s, c in enumerate((0.44, 0.46, 0.45))])
    torque = pd.DataFrame([episode("torque", "soft", "trot", 0, 1.0, 1.19), episode("torque", "soft", "trot", 1, 1.0, 1.23),
                           episode("torque", "soft", "trot", 2, 1.0, None, success=False, abort_time=0.32),
                           episode("torque", "soft", "trot", 0, 3.0, None, success=False, abort_time=0.4)])
    got = cells(pd_side, torque)
    assert [(c.gait, c.vx) for c in got] == [("trot", 3.0), ("trot", 1.0)]  # the paper's command order
    three, one = got
    assert three.pd.n == 0 and three.torque.ran == 0 and three.share is None and three.paper == 1.36
    assert (one.torque.ran, one.torque.n, one.pd.ran) == (2, 3, 3)
    assert one.torque.cot == pytest.approx(1.21) and one.pd.cot == pytest.approx(0.45)
    assert one.share == pytest.approx((1.21 - 0.45) / (1.41 - 0.45))
    assert seeds_text(one.torque) == "s0 1.19, s1 1.23, s2 fell at 0.32 s"
    text = render(got, "pd.csv", "torque.csv")
    assert "### Table 2 (soft constraints)" in text
    assert "| Trot | 1 | 1.41 | 1.21 ± 0.03 (2/3) | 0.45 ± 0.01 (3/3) | 0.79 |" in text
    assert "| Trot | 3 | 1.36 | n/d (0/1) | not run | - |" in text
    assert "1 of 1 between PD and the paper" in text


def test_each_side_takes_its_own_action_space_and_sets_only_when_asked(tmp_path, capsys):
    rows = [episode("pd", "soft", "trot", 0, 1.0, 0.45), episode("pd_set", "soft", "trot", 0, 1.0, 0.3)]
    f = tmp_path / "pd.csv"
    pd.DataFrame(rows).to_csv(f, index=False)
    assert set(load_side(f, "pd")["action"]) == {"pd"}
    assert set(load_side(f, "pd", with_sets=True)["action"]) == {"pd", "pd_set"}
    with pytest.raises(ThreeWayError, match=r"pd\.csv: column action holds \['pd', 'pd_set'\]; this side takes torque runs only"):
        load_side(f, "torque")
    with pytest.raises(SystemExit) as exc:
        main([str(f), str(f)])
    assert exc.value.code == 2 and "this side takes torque runs only" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([str(f), str(tmp_path / "absent.csv")])
    assert "absent.csv: no such file or directory" in capsys.readouterr().err
    t = tmp_path / "torque.csv"
    pd.DataFrame([episode("torque", "hard", "pace", 1, 2.0, 1.6)]).to_csv(t, index=False)
    main([str(f), str(t), "--out", str(tmp_path / "three.md")])
    text = (tmp_path / "three.md").read_text()
    assert "### Table 3 (hard constraints)" in text and "| Pace | 2 | 1.58 | 1.60 (1/1) | not run | - |" in text
