"""Tables, per-seed tables and quality targets rebuilt from reports' episodes.csv alone, on hand-made
episodes: one file, or a grid analysed in two parts merged; every bad input is refused with the file
named before anything is written."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from analysis.__main__ import main as analysis_main
from analysis.compute.targets import check_all
from analysis.load.results import COLUMNS, read_episodes


def job_rows(mode: str, gait: str, seed: int, match: float, fall_at_3: bool = False) -> list[dict]:
    """One torque job's three evaluated episodes (1, 2, 3 m/s), as a report writes them."""
    job = f"constraints={mode},control=torque,gait={gait},seed={seed}"
    rows = []
    for v in (3.0, 2.0, 1.0):
        fell = fall_at_3 and v == 3.0
        rows.append(dict(mode=mode, action="torque", gait=gait, seed=seed, job=job, command=f"{{{v:g}, 0, 0}}",
                         vx_cmd=v, episode=0, success=not fell, aborted=fell, abort_reason="height" if fell else None,
                         abort_time_s=0.5 if fell else None, time_s=0.5 if fell else 10.0,
                         mean_forward_speed=0.97 * v, distance_m=9.7 * v, energy_j=1000.0 * v, cot=0.4 + 0.2 * v,
                         gait_match=match, runs_gait=gait, source="eval.json", flag=None))
    return rows


def write(path, rows) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows, columns=COLUMNS).to_csv(path, index=False)
    return str(path)


@pytest.fixture
def two_parts(tmp_path):
    """A soft trot grid of seeds 0-2 whose seed 2 was analysed apart from the others."""
    first = write(tmp_path / "grid" / "episodes.csv",
                  job_rows("soft", "trot", 0, 0.9) + job_rows("soft", "trot", 1, 0.85, fall_at_3=True))
    second = write(tmp_path / "rerun" / "episodes.csv", job_rows("soft", "trot", 2, 0.6))
    return first, second


def test_two_parts_merge_into_one_grid_with_its_targets(two_parts, tmp_path):
    first, second = two_parts
    out = tmp_path / "all"
    source = Path(first).read_text()
    assert analysis_main([first, second, "--out", str(out)]) == 0
    eps = pd.read_csv(out / "episodes.csv")
    assert len(eps) == 9 and sorted(set(eps["seed"])) == [0, 1, 2]
    cells = pd.read_csv(out / "tables.csv").set_index(["gait", "command"])
    one = cells.loc[("trot", "{1, 0, 0}")]
    assert one["n"] == 3 and one["successes"] == 3 and abs(one["gait_match"] - (0.9 + 0.85 + 0.6) / 3) < 1e-9
    three = cells.loc[("trot", "{3, 0, 0}")]
    assert three["successes"] == 2 and three["falls"] == 1 and three["status"] == "partial"
    assert abs(three["cot_mean"] - 1.0) < 1e-9  # the fall's CoT is not averaged in
    by_seed = pd.read_csv(out / "gait_match_by_seed.csv")
    assert set(by_seed["seed"]) == {0, 1, 2}
    summary = (out / "summary.md").read_text()
    assert "2 jobs" not in summary and "3 jobs, 9 episodes" in summary
    # the targets on the merged grid: seed 2's trot misses the gait match, one of nine cells fell
    checks = {c.name: c for c in check_all(eps)}
    assert not checks["gait"].passed and "trot s2 0.60 < 0.70 (by 0.10)" == checks["gait"].shortfall
    assert checks["success"].measured == "8/9 (89%)" and checks["success"].passed
    assert "trot s2 0.60 < 0.70 (by 0.10)" in summary and "8/9 (89%)" in summary
    assert Path(first).read_text() == source  # a source is read, never rewritten


def test_one_file_rebuilds_beside_itself_and_leaves_its_report_alone(two_parts):
    first, _ = two_parts
    grid = pd.read_csv(first)
    report_md = Path(first).parent / "report.md"
    report_md.write_text("# the full report, figures and all\n")
    assert analysis_main([first]) == 0
    assert report_md.read_text() == "# the full report, figures and all\n"
    folder = report_md.parent
    assert {"tables.csv", "tables.md", "summary.md", "gait_match_by_seed.csv", "named_gaits.csv"} <= {
        p.name for p in folder.iterdir()}
    pd.testing.assert_frame_equal(pd.read_csv(first), grid)  # the source itself is untouched


def test_a_job_in_both_parts_is_refused_and_nothing_is_written(two_parts, tmp_path, capsys):
    first, _ = two_parts
    again = write(tmp_path / "again" / "episodes.csv", job_rows("soft", "trot", 1, 0.85))
    out = tmp_path / "all"
    assert analysis_main([first, again, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "again/episodes.csv: job constraints=soft,control=torque,gait=trot,seed=1 is also in" in err
    assert "grid/episodes.csv" in err and not out.exists()


def test_bad_inputs_name_their_file(two_parts, tmp_path, capsys):
    first, second = two_parts
    out = tmp_path / "all"
    assert analysis_main([first, second]) == 2
    assert "2 episodes.csv to merge: name the directory they go to (--out)" in capsys.readouterr().err
    cut = tmp_path / "cut.csv"
    pd.read_csv(first).drop(columns=["gait_match"]).to_csv(cut, index=False)
    assert analysis_main([first, str(cut), "--out", str(out)]) == 2
    assert f"{cut}: not a report's episodes.csv (no column gait_match)" in capsys.readouterr().err
    assert analysis_main([first, str(tmp_path / "absent.csv"), "--out", str(out)]) == 2
    assert "absent.csv: not readable as a report's episodes.csv" in capsys.readouterr().err
    assert analysis_main([first, str(tmp_path), "--out", str(out)]) == 2
    assert "merged only as reports' episodes.csv" in capsys.readouterr().err
    assert analysis_main([first, "--source", "mcap", "--out", str(out)]) == 2
    assert "--source mcap and --success recompute from a sweep's logs" in capsys.readouterr().err
    assert not out.exists()


def test_a_file_from_before_footfalls_were_named_still_reads(tmp_path):
    old = tmp_path / "old.csv"
    pd.DataFrame(job_rows("hard", "pace", 0, 0.8)).drop(columns=["runs_gait", "flag"]).to_csv(old, index=False)
    eps = read_episodes([old])
    assert eps["runs_gait"].isna().all() and eps["flag"].isna().all() and len(eps) == 3


def test_another_energy_definition_comes_from_the_csvs_own_columns(tmp_path, capsys):
    rows = job_rows("soft", "trot", 0, 0.9)
    for r in rows:
        r.update(energy_signed_j=r["energy_j"], cot_signed=r["cot"], energy_positive_j=2 * r["energy_j"],
                 cot_positive=2 * r["cot"], energy_absolute_j=3 * r["energy_j"], cot_absolute=3 * r["cot"])
    path = write(tmp_path / "r" / "episodes.csv", rows)
    assert analysis_main([path, "--energy", "positive", "--out", str(tmp_path / "pos")]) == 0
    cells = pd.read_csv(tmp_path / "pos" / "tables.csv")
    at1 = cells[cells["command"] == "{1, 0, 0}"].iloc[0]
    assert at1["cot_mean"] == pytest.approx(2 * (0.4 + 0.2))
    # a report from before the columns: refused, the file and the column named, nothing written
    old = write(tmp_path / "old" / "episodes.csv", job_rows("soft", "trot", 0, 0.9))
    assert analysis_main([old, "--energy", "positive", "--out", str(tmp_path / "none")]) == 2
    assert f"{old}: no column energy_positive_j, cot_positive" in capsys.readouterr().err
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize("column, value, says", [
    ("vx_cmd", "fast", "'fast' is not a number"),
    ("cot", "abc", "'abc' is not a number"),
    ("success", "maybe", "'maybe' is not True or False"),
])
def test_a_cell_of_the_wrong_kind_is_one_line_naming_file_column_and_line(tmp_path, capsys, column, value, says):
    rows = job_rows("soft", "trot", 0, 0.9)
    path = tmp_path / "r" / "episodes.csv"
    write(path, rows)
    df = pd.read_csv(path, dtype=str)
    df.loc[1, column] = value
    df.to_csv(path, index=False)
    assert analysis_main([str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {path}: column {column}, line 3: {says}"]
    assert not (tmp_path / "out").exists()


def test_a_grid_in_parts_links_each_parts_pictures_and_policies_and_names_what_is_absent(two_parts, tmp_path):
    """The merged page shows every job's footfall diagram, animation and kept policy where its part's
    report has them (linked, not copied), and lists per part what it lacks."""
    import json

    first, _ = two_parts
    grid = Path(first).parent
    s0 = "constraints=soft,control=torque,gait=trot,seed=0"
    (grid / "gait_soft_torque_trot_s0.png").write_bytes(b"png")
    (grid / "anim_soft_torque_trot_s0_1ms.gif").write_bytes(b"gif")
    (grid / "anim_soft_torque_trot_s10_1ms.gif").write_bytes(b"gif")  # seed 10's, not seed 1's
    (grid / "policies" / s0).mkdir(parents=True)
    (grid / "policies" / s0 / "policy.json").write_text("{}")
    (grid / "report.json").write_text(json.dumps({
        "figures": [["Figure 2: Trot, seed 0", "gait_soft_torque_trot_s0.png"], ["CoT", "cot_vs_speed.png"]],
        "animations": [["Trot, seed 0, 1 m/s", "anim_soft_torque_trot_s0_1ms.gif"],
                       ["Trot, seed 10, 1 m/s", "anim_soft_torque_trot_s10_1ms.gif"]]}))
    out = tmp_path / "all"
    assert analysis_main([first, str(tmp_path / "rerun" / "episodes.csv"), "--out", str(out)]) == 0
    md = (out / "summary.md").read_text()
    assert "![Figure 2: Trot, seed 0](../grid/gait_soft_torque_trot_s0.png)" in md
    assert "- [Trot, seed 0, 1 m/s](../grid/anim_soft_torque_trot_s0_1ms.gif)" in md and "seed 10" not in md
    assert f"- [{s0}](../grid/policies/{s0}/)" in md
    missing = md.split("## Missing or damaged", 1)[1]
    s1 = "constraints=soft,control=torque,gait=trot,seed=1"
    for what in ("footfall diagram", "animation", "exported policy"):
        assert f"no {what} for 1 of its 2 job(s): {s1}" in missing
    assert ("rerun: an episodes.csv with no report beside it: no figures, animations or policies for its 1 job(s): "
            "constraints=soft,control=torque,gait=trot,seed=2") in missing
    assert "not in these episodes (rows of the paper's Tables 2-3): Canter, Half bound, Pace" in missing
    assert "../grid/anim_soft_torque_trot_s0_1ms.gif" in (out / "summary.html").read_text()
