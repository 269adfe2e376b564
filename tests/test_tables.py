"""Table cells on hand-made episodes: CoT over the runs of the full duration only, falls counted and
timed beside it, a row that does not run its gait marked, and the CoT trend against the paper's."""

from __future__ import annotations

import pandas as pd

from analysis.tables import _cell_text, _measured, speed_trends


def episodes(rows) -> pd.DataFrame:
    """rows: (aborted, abort time, CoT, match, named gait)."""
    return pd.DataFrame([dict(success=not a, aborted=a, abort_time_s=t, cot=c, gait_match=m, runs_gait=g)
                         for a, t, c, m, g in rows])


def test_a_cell_averages_its_full_runs_and_times_its_falls():
    # the report's old rotary gallop cell at 3 m/s: two falls (CoT 2.18, 1.73) and one 10 s run (0.73)
    sel = episodes([(True, 0.42, 2.18, 0.6, "canter"), (True, 0.61, 1.73, 0.5, "canter"),
                    (False, None, 0.73, 0.8, "rotary_gallop")])
    m = _measured(sel, "rotary_gallop")
    assert m["cot_mean"] == 0.73 and m["cot_std"] is None and m["n_cot"] == 1
    assert m["falls"] == 2 and m["fall_times"] == "0.42, 0.61"
    assert abs(m["gait_match"] - 0.6333) < 1e-3 and m["not_gait"] and m["runs_gait"] == "canter"
    row = {**m, "status": "partial", "successes": 1, "n": 3, "gait_label": "Rotary gallop"}
    assert _cell_text(row) == "0.73 (partial 1/3; falls at 0.42, 0.61 s) [not rotary gallop: match 0.633, runs canter]"


def test_a_cell_of_falls_has_no_cot_and_the_row_without_a_reference_is_never_marked():
    sel = episodes([(True, 0.3, 1.1, 0.0, "irregular")] * 3)
    m = _measured(sel, "none")
    assert m["cot_mean"] is None and m["falls"] == 3 and m["gait_match"] is None and not m["not_gait"]
    row = {**m, "status": "abort", "successes": 0, "n": 3, "gait_label": "Without gait reference"}
    assert _cell_text(row) == "n/d (abort 0/3; falls at 0.30, 0.30, 0.30 s)"


def test_speed_trends_name_each_rows_direction_against_the_papers():
    cells = pd.DataFrame([
        dict(mode="soft", gait="trot", gait_label="Trot", command=c, cot_mean=v, paper_cot=p)
        for c, v, p in (("{3, 0, 0}", 0.72, 1.36), ("{2, 0, 0}", 0.56, 1.36), ("{1, 0, 0}", 0.39, 1.41))
    ] + [
        dict(mode="soft", gait="pace", gait_label="Pace", command=c, cot_mean=v, paper_cot=p)
        for c, v, p in (("{3, 0, 0}", 0.5, 1.42), ("{2, 0, 0}", None, 1.47), ("{1, 0, 0}", 0.6, 1.57))
    ])
    text = speed_trends(cells[cells["mode"] == "soft"])
    assert "Trot: ours rises (0.39 -> 0.56 -> 0.72), the paper's falls (1.41 -> 1.36 -> 1.36)" in text
    assert "Pace: ours not comparable (no 10 s run at 2 m/s)" in text
