"""Table cells on hand-made episodes: CoT over the runs of the full duration only, falls counted and
timed beside it, a row that does not run its gait marked, and the CoT trend against the paper's."""

from __future__ import annotations

import re

import pandas as pd
import pytest

from analysis.compute.cells import _measured
from analysis.render.tables import _cell_text, speed_trends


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
    row = {**m, "status": "partial", "successes": 1, "n": 3, "gait": "rotary_gallop", "gait_label": "Rotary gallop"}
    assert _cell_text(row) == "0.73 (partial 1/3; falls at 0.42, 0.61 s) [not rotary gallop: canter footfalls (match 0.63)]"


def test_a_marker_never_contradicts_itself_and_a_tie_is_shown_as_one():
    from analysis.compute.cells import commonest
    from analysis.render.tables import not_gait_text

    assert not_gait_text("pace", "Pace", "pace", 0.611) == "pace footfalls, off the reference's timing (match 0.61)"
    assert commonest(pd.Series(["trot", "irregular", "canter"])) == ("mixed: canter 1, irregular 1, trot 1", 1)
    assert commonest(pd.Series(["trot", "trot", "canter"])) == ("trot", 2)
    assert not_gait_text("trot", "Trot", "mixed: canter 1, trot 1", 0.5) == (
        "not trot: footfalls mixed: canter 1, trot 1 (match 0.50)")


def test_a_run_that_stood_is_no_success_and_has_no_cot():
    from analysis.load.results import stood

    assert stood([False, False, True], [0.006, 0.9, 0.0], [1.0, 1.0, 1.0]).tolist() == [True, False, False]
    sel = episodes([(False, None, -0.43, 0.2, "irregular")] * 2).assign(success=False, stood=True)
    m = _measured(sel, "trot")
    assert m["cot_mean"] is None and m["stood"] == 2 and m["falls"] == 0
    row = {**m, "status": "stood", "successes": 0, "n": 2, "gait": "trot", "gait_label": "Trot"}
    assert _cell_text(row).startswith("n/d (stood 2/2)")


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


def test_the_cot_figure_draws_the_tables_cells(tmp_path, monkeypatch):
    """Hand-made episodes with a fall: the figure's line points are the table's cells, the fall left out."""
    import numpy as np

    from analysis.compute.cells import cells
    from analysis.render import figures

    rows = []
    for seed, (c1, c2, c3) in enumerate(((0.40, 0.60, 0.90), (0.50, 0.70, None), (0.45, 0.65, 1.10))):
        for v, c in ((1.0, c1), (2.0, c2), (3.0, c3)):
            fell = c is None
            rows.append(dict(mode="soft", action="torque", gait="trot", seed=seed, job=f"s{seed}", command=f"{{{v:g}, 0, 0}}",
                             vx_cmd=v, episode=0, success=not fell, aborted=fell, abort_time_s=0.4 if fell else None,
                             cot=4.7 if fell else c, gait_match=0.9, runs_gait="trot", flag=""))
    df = pd.DataFrame(rows)
    table = cells(None, df)
    drawn = []
    real_close = figures.plt.close
    monkeypatch.setattr(figures.plt, "close", lambda fig: (drawn.append(fig), real_close(fig)))
    assert figures.cot_vs_speed(table, df, tmp_path / "c.png", "signed") is not None
    line = drawn[-1].axes[0].lines[0]
    trot = table[table["gait"] == "trot"].set_index("command")
    want = [trot.loc[f"{{{v:g}, 0, 0}}", "cot_mean"] for v in (1.0, 2.0, 3.0)]
    np.testing.assert_allclose(np.asarray(line.get_ydata(), float), np.asarray(want, float))
    assert want[2] == 1.0  # the 3 m/s cell: the two 10 s runs, not the fall's 4.7
    np.testing.assert_allclose(np.asarray(line.get_xdata(), float), [1.0, 2.0, 3.0])


def test_a_cell_that_does_not_run_its_gait_is_hatched_in_both_html_pages(tmp_path):
    from analysis.compute.cells import cells
    from analysis.render.page import markdown_page
    from analysis.render.tables import NOT_GAIT_STYLE, render_html, render_markdown

    rows = [dict(mode="soft", action="torque", gait=g, seed=0, job=g, command="{1, 0, 0}", vx_cmd=1.0, episode=0,
                 success=True, aborted=False, abort_time_s=None, cot=0.5, gait_match=m, runs_gait=r, flag="",
                 mean_forward_speed=1.0)
            for g, m, r in (("trot", 0.9, "trot"), ("pace", 0.2, "trot"))]
    table = cells(None, pd.DataFrame(rows))
    assert render_html(table, "signed").count(NOT_GAIT_STYLE) == 2  # the pace cell and the legend
    page = markdown_page(render_markdown(table, "signed"), "t", tmp_path)
    assert page.count(NOT_GAIT_STYLE) == 1 and "[not pace: trot footfalls (match 0.20)]" in page


def test_a_pipe_in_a_gait_label_keeps_every_table_and_page_cell_in_place(tmp_path):
    from analysis.render import markdown as md
    from analysis.render.page import markdown_page

    line = md.row(["trot | fast", "0.50"])
    assert md.cells(line) == ["trot | fast", "0.50"]
    page = markdown_page("\n".join([*md.head(["gait", "CoT"]), line]), "t", tmp_path)
    assert re.findall(r"<td[^>]*>(.*?)</td>", page) == ["trot | fast", "0.50"]


def test_an_animation_plays_in_the_page_as_an_image_or_a_video_inlined_or_linked(tmp_path):
    from analysis.render.page import markdown_page

    (tmp_path / "a.gif").write_bytes(b"GIF89a")
    (tmp_path / "a.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    md = "## Animations\n\n- [Trot at 1 m/s](a.gif)\n- [Pace at 2 m/s](a.mp4)\n"
    inlined = markdown_page(md, "t", tmp_path, inline=True)
    assert "<img src='data:image/gif;base64," in inlined
    assert "<video src='data:video/mp4;base64," in inlined and "autoplay loop muted" in inlined
    linked = markdown_page(md, "t", tmp_path, inline=False)
    assert "<img src='a.gif'" in linked and "<video src='a.mp4' title='Pace at 2 m/s'" in linked
    assert "<figcaption>Pace at 2 m/s</figcaption>" in linked


def _episode(aborted: bool, speed: float, cot: float):
    from gait_sweep.run.outcome import EpisodeResult

    return EpisodeResult(aborted=aborted, abort_time_s=0.4 if aborted else None, abort_reason="height" if aborted else "",
                         time_s=0.4 if aborted else 10.0, mean_forward_speed=speed, mean_tracking_error=abs(1 - speed),
                         gait_match=0.8, distance_m=10 * speed, energy_j={"signed": 1.0}, cot={"signed": cot},
                         duty_factor=[0.5] * 4, stride_frequency_hz=2.0)


def test_the_terminal_report_and_tensorboard_give_the_tables_cot_and_successes(capsys):
    # a fall (CoT 4.7), a standing run (-0.43) and two that track: the tables' cell is their mean, 0.8
    from gait_sweep.run.evaluation import print_report
    from gait_sweep.run.outcome import CommandResult, EvalResult
    from gait_sweep.run.tb_summary import metrics_of

    runs = [_episode(True, 0.3, 4.7), _episode(False, 0.01, -0.43), _episode(False, 0.98, 0.7), _episode(False, 1.0, 0.9)]
    cmd = CommandResult(command=[1.0, 0.0, 0.0], episodes=4, success=3, aborted=1, mean_forward_speed=0.6,
                        mean_tracking_error=0.4, survived_fraction=0.76, abort_times_s=[0.4], abort_reasons=["height"],
                        distance_m=6.0, energy_j={"signed": 1.0}, cot={"signed": 1.22}, duty_factor=[0.5] * 4,
                        stride_frequency_hz=2.0, footfall_order=[], contact_diagram=[], runs=runs, gait_match=0.8)
    result = EvalResult(checkpoint="model_9.pt", duration_s=10.0, aborts=["height"], gait="trot", gait_sequence=[],
                        mass_kg=50.0, energy_definitions=["signed"], energy_default="signed", min_distance_m=0.5,
                        mcap=None, commands=[cmd], min_speed_fraction=0.5)
    assert cmd.tracked_cot("signed", 0.5) == pytest.approx(0.8) and len(cmd.tracked(0.5)) == 2
    metrics = metrics_of(result)
    assert metrics["eval/vx1/cot_signed"] == pytest.approx(0.8) and metrics["eval/vx1/success"] == 0.5
    print_report(result)
    line = next(x for x in capsys.readouterr().out.splitlines() if x.strip().startswith("{1, 0, 0}"))
    assert "   0.800 " in line and " 2/4, stood 1 (below 0.5 of the command), abort at 0.40 s (height)" in line
    assert "1.22" not in line
