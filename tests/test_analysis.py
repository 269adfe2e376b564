"""The analysis package on a real tiny sweep made here: a 2-job multirun whose Hydra callback builds
the report, every output parsed back, table values against eval.json, re-analysis from MCAP, and a
damaged copy of the sweep (one job deleted, one MCAP truncated)."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.__main__ import main as analysis_main
from analysis.load.sweep import SweepError, load_sweep
from analysis.report import build_report

GAITS = ("pace", "trot")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("sweep") / "grid"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", f"gait={','.join(GAITS)}", "constraints=soft",
                        "train=smoke", "eval.duration_s=1.0", "eval.select.duration_s=0.2", "eval.min_distance_m=1e-3",
                        "eval.min_speed_fraction=0",  # smoke policies barely move: count them as runs
                        f"hydra.sweep.dir={root}"], cwd=root.parent, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return root


def _eval(sweep: Path, gait: str) -> dict:
    job = next(p for p in sweep.iterdir() if f"gait={gait}" in p.name)
    return json.loads((job / "eval.json").read_text())


def test_a_folder_of_committed_policies_reads_as_a_sweep_of_their_evaluations(tmp_path):
    from analysis.levers import main as levers_main

    committed = Path(__file__).resolve().parents[1] / "docs/results/convergence/policies"
    for name in ("trot_100hz_s1", "pace_100hz_s1"):
        shutil.copytree(committed / name, tmp_path / "kept" / name)
    (tmp_path / "kept" / "pace_100hz_s1" / "eval.json").unlink()
    sweep = load_sweep(tmp_path / "kept")
    by_gait = {j.gait: j for j in sweep.jobs}
    assert sorted(by_gait) == ["pace", "trot"] and by_gait["trot"].seed == 1 and by_gait["trot"].action == "torque"
    assert by_gait["trot"].eval is not None and len(by_gait["trot"].eval.commands) == 3
    assert by_gait["pace"].eval is None
    assert by_gait["pace"].problem == f"no eval.json beside {tmp_path / 'kept' / 'pace_100hz_s1' / 'policy.json'}"
    assert len(load_sweep(tmp_path / "kept" / "trot_100hz_s1").jobs) == 1  # one policy's own folder
    out = tmp_path / "levers.md"
    assert levers_main([f"kept={tmp_path / 'kept'}", "--gaits", "trot", "--out", str(out)]) == 0
    assert "| kept | trot | 1 | 0.84 (trot); ran 5/5; 0.97 m/s, CoT 0.40 |" in out.read_text()


@pytest.mark.slow
def test_multirun_end_builds_the_report_and_every_file_parses(sweep):
    rep = sweep / "report"
    for name in ("report.html", "report.md", "report.json", "tables.csv", "tables.md", "tables.tex",
                 "tables.html", "episodes.csv", "training_soft_pd.png", "cot_vs_speed.png", "training_reward.png",
                 "gait_soft_pd_trot_s0.png", "gait_soft_pd_pace_s0.png"):
        assert (rep / name).is_file(), name
    # Hydra records 1e-3 as 0.001: the finished jobs are the ones the multirun asked for, none missing
    assert not any("job directory absent" in p for p in json.loads((rep / "report.json").read_text())["problems"])
    cells = pd.read_csv(rep / "tables.csv")
    assert set(cells["gait"]) == set(GAITS) and set(cells["command"]) == {"{3, 0, 0}", "{2, 0, 0}", "{1, 0, 0}"}
    assert set(cells["paper_cot"]) <= {1.42, 1.47, 1.57, 1.36, 1.41}
    md = (rep / "tables.md").read_text()
    assert "Table 2 (soft constraints), PD-target actions" in md and "| Trot |" in md and "| Pace |" in md
    tex = (rep / "tables.tex").read_text()
    assert tex.count("\\begin{tabular}") == tex.count("\\end{tabular}") == 1 and "\\cellcolor" in tex
    HTMLParser().feed((rep / "report.html").read_text())  # parses
    page = (rep / "report.html").read_text()
    assert page.count("data:image/png;base64,") == len(json.loads((rep / "report.json").read_text())["figures"])
    for png in rep.glob("*.png"):
        img = mpimg.imread(png)
        assert img.shape[0] > 200 and img.shape[1] > 400


@pytest.mark.slow
def test_a_reports_kept_policies_draw_its_training_figures_again(sweep, tmp_path):
    from analysis.load.trainlog import scalars

    policies = sweep / "report" / "policies"
    job = next(policies.glob("*gait=trot*"))
    assert not list(job.glob("events.out.tfevents.*"))
    ours, theirs = scalars(job)["Loss/value"], scalars(sweep / job.name)["Loss/value"]
    assert ours.index.tolist() == theirs.index.tolist()
    assert ours.to_numpy() == pytest.approx(theirs.to_numpy(), rel=1e-5)
    build_report(policies, tmp_path / "again", policies=False)
    assert (tmp_path / "again" / "training_soft_pd.png").is_file()


@pytest.mark.slow
def test_the_report_holds_every_section_in_both_formats_and_no_absolute_path(sweep):
    """report.html holds the sections report.md holds; the sweep is named relative to where the report
    was built (the sweep's parent here); every episode's footfalls are named."""
    from gait_sweep.mdp.footfall import GAIT_NAMES

    rep = sweep / "report"
    md, page = (rep / "report.md").read_text(), (rep / "report.html").read_text()
    for heading in ("Gait match per seed", "The gait each policy runs", "Quality targets"):
        assert heading in md and heading in page, heading
    assert "Figure 2: Trot" in md and "; its footfalls name: " in md  # the per-job figure names the gait run
    info = json.loads((rep / "report.json").read_text())
    assert info["sweep"] == sweep.name and f"sweep directory: {sweep.name}" in md
    assert str(sweep.parent) not in md + page + (rep / "report.json").read_text()
    named = pd.read_csv(rep / "named_gaits.csv")
    assert set(named["runs_gait"]) <= set(GAIT_NAMES) and len(named) == len(GAITS) * 3  # gait x command, 1 seed
    for gait in GAITS:
        for c in _eval(sweep, gait)["commands"]:
            assert all(r["footfall"]["gait"] in GAIT_NAMES for r in c["runs"])


@pytest.mark.slow
def test_table_values_equal_the_eval_outputs(sweep):
    cells = pd.read_csv(sweep / "report" / "tables.csv")
    for gait in GAITS:
        results = _eval(sweep, gait)
        for c in results["commands"]:
            label = "{" + ", ".join(f"{x:g}" for x in c["command"]) + "}"
            row = cells[(cells["gait"] == gait) & (cells["command"] == label)].iloc[0]
            ours = c["cot"]["signed"]
            assert (np.isnan(row["cot_mean"]) if ours is None else row["cot_mean"] == pytest.approx(ours, rel=1e-12))
            assert row["successes"] == c["success"] and row["n"] == c["episodes"]
            if ours is not None:
                assert row["diff"] == pytest.approx(ours - row["paper_cot"], rel=1e-9)


@pytest.mark.slow
def test_reanalysis_from_mcap_follows_the_energy_definitions(sweep, tmp_path):
    tables = {}
    for energy in ("signed", "positive", "absolute"):
        build_report(sweep, tmp_path / energy, energy=energy, source="mcap")
        tables[energy] = pd.read_csv(tmp_path / energy / "tables.csv").set_index(["gait", "command"])
    signed_eval = pd.read_csv(sweep / "report" / "tables.csv").set_index(["gait", "command"])
    s, p, a = (tables[k]["cot_mean"] for k in ("signed", "positive", "absolute"))
    defined = s.notna()
    assert defined.any()
    # recomputed from the log, the paper's signed CoT is the online one; positive work >= signed, and
    # sum |tau dq| >= positive work, cell by cell
    np.testing.assert_allclose(s[defined], signed_eval["cot_mean"][defined], rtol=1e-9)
    assert (p[defined] >= s[defined] - 1e-12).all() and (a[defined] >= p[defined] - 1e-12).all()
    assert (a[defined] > s[defined]).any()
    # a stricter success rule can only lower the success counts
    build_report(sweep, tmp_path / "strict", success="speed:0.01", source="mcap")
    strict = pd.read_csv(tmp_path / "strict" / "tables.csv").set_index(["gait", "command"])
    assert (strict["successes"] <= signed_eval["successes"]).all()


@pytest.mark.slow
def test_damaged_sweep_still_reports_and_marks_what_is_missing(sweep, tmp_path):
    broken = tmp_path / "broken"
    shutil.copytree(sweep, broken, ignore=shutil.ignore_patterns("report*"))
    pace = next(p for p in broken.iterdir() if "gait=pace" in p.name)
    trot = next(p for p in broken.iterdir() if "gait=trot" in p.name)
    shutil.rmtree(pace)
    data = (trot / "eval.mcap").read_bytes()
    (trot / "eval.mcap").write_bytes(data[: len(data) // 3])
    assert analysis_main([str(broken)]) == 0
    report = json.loads((broken / "report" / "report.json").read_text())
    problems = "\n".join(report["problems"])
    assert "gait=pace" in problems and "missing (job directory absent)" in problems
    assert "eval.mcap damaged" in problems and "incomplete file" in problems
    cells = pd.read_csv(broken / "report" / "tables.csv")
    assert set(cells[cells["gait"] == "pace"]["status"]) == {"missing"}
    assert set(cells[cells["gait"] == "trot"]["status"]) != {"missing"}  # eval.json still holds its numbers
    md = (broken / "report" / "report.md").read_text()
    assert "missing (job directory absent)" in md and "damaged" in md
    # re-analysis from the damaged log: what could not be read is missing or flagged, never invented
    build_report(broken, tmp_path / "re", source="mcap", energy="positive")
    re_cells = pd.read_csv(tmp_path / "re" / "tables.csv")
    assert set(re_cells["status"]) <= {"missing", "success", "abort", "partial"}


@pytest.mark.slow
def test_episodes_a_log_ends_before_their_end_are_left_out(sweep, tmp_path):
    """A log that stops before the evaluation's duration (a cut file: here the record says the episodes
    ran 5 s, the log holds 1 s of them) proves neither a success nor an abort: such episodes are left
    out of a re-analysis and the job says so; aborted ones, complete up to their abort, stay."""
    cut = tmp_path / "cut"
    shutil.copytree(sweep, cut, ignore=shutil.ignore_patterns("report*"))
    trot = next(p for p in cut.iterdir() if "gait=trot" in p.name)
    record = json.loads((trot / "eval.json").read_text())
    record["duration_s"] = 5.0
    (trot / "eval.json").write_text(json.dumps(record))
    build_report(cut, tmp_path / "re", source="mcap", energy="positive")
    eps = pd.read_csv(tmp_path / "re" / "episodes.csv")
    trot_eps = eps[eps["gait"] == "trot"]
    assert not trot_eps["success"].astype(bool).any() and trot_eps["aborted"].astype(bool).all()
    problems = "\n".join(json.loads((tmp_path / "re" / "report.json").read_text())["problems"])
    ran_full = sum(r["time_s"] >= 1.0 - 1e-6 for c in record["commands"] for r in c["runs"])
    assert problems.count("episode left out") == ran_full > 0


def test_an_unrelated_directory_gets_a_clear_error(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(SweepError, match="not a gait_sweep sweep"):
        load_sweep(tmp_path)
    assert analysis_main([str(tmp_path)]) == 2
    assert "not a gait_sweep sweep or run directory" in capsys.readouterr().err
    assert analysis_main([str(tmp_path / "nope")]) == 2


@pytest.mark.slow
def test_report_lists_each_seeds_gait_match_and_positive_work(sweep):
    rep = sweep / "report"
    by_seed = pd.read_csv(rep / "gait_match_by_seed.csv")
    for gait in GAITS:
        for c in _eval(sweep, gait)["commands"]:
            label = "{" + ", ".join(f"{x:g}" for x in c["command"]) + "}"
            row = by_seed[(by_seed["gait"] == gait) & (by_seed["command"] == label) & (by_seed["seed"] == 0)].iloc[0]
            assert row["gait_match"] == pytest.approx(c["gait_match"], rel=1e-12)
            assert row["successes"] == c["success"] and row["n"] == c["episodes"]
    md = (rep / "report.md").read_text()
    assert "### Gait match per seed" in md and "| soft | PD-target actions | Pace |" in md
    assert "## The same cells under positive work" in md and "CoT (positive energy)" in md


@pytest.mark.slow
def test_torque_and_pd_runs_get_tables_of_their_own(sweep, tmp_path):
    mixed = tmp_path / "mixed"
    shutil.copytree(sweep, mixed, ignore=shutil.ignore_patterns("report*"))
    run = mixed / "torque_trot"  # a real torque-output job beside the PD ones
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "gait=trot", "control=torque", "train=smoke",
                        "control.prior.end_iteration=1", "eval.duration_s=0.5", "eval.select.duration_s=0.2",
                        "eval.min_distance_m=0.001",
                        f"hydra.run.dir={run}"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    build_report(mixed)
    cells = pd.read_csv(mixed / "report" / "tables.csv")
    assert set(cells["action"]) == {"pd", "torque"}
    torque = cells[cells["action"] == "torque"]
    assert set(torque["table"]) == {"Table 2 (soft constraints), torque actions"} and set(torque["gait"]) == {"trot"}
    pd_trot = cells[(cells["action"] == "pd") & (cells["gait"] == "trot")]
    assert (pd_trot["n"] == 1).all() and (torque["n"] == 1).all()  # one episode each: nothing mixed
    episodes = pd.read_csv(mixed / "report" / "episodes.csv")
    assert set(episodes[episodes["job"] == run.name]["action"]) == {"torque"}
    md = (mixed / "report" / "report.md").read_text()
    assert "| soft | torque actions | Trot |" in md and "| soft | PD-target actions | Trot |" in md
    assert (mixed / "report" / "training_soft_torque.png").is_file()

    # the action-space comparison pairs the two trots, one row per action space, with each job's CoTs
    from analysis.action_space import collect
    from analysis.load.paper import paper_cot
    from analysis.render.action_space import summary_table

    cells = collect([mixed], gaits={"trot"})
    assert {c.action for c in cells} == {"pd", "torque"} and all(c.seed == 0 for c in cells)
    torque_eval = json.loads((run / "eval.json").read_text())
    at_1 = next(c for c in cells if c.action == "torque" and c.vx == 1.0)
    ref = next(c for c in torque_eval["commands"] if c["command"][0] == 1.0)
    assert at_1.speed == ref["mean_forward_speed"] and at_1.cot == ref["cot"] and at_1.ran_full == (
        ref["success"] == ref["episodes"])
    md = summary_table(cells)
    assert paper_cot("soft", "trot", 1.0) == 1.41 and paper_cot("hard", "none", 3.0) == 1.46  # Tables 2, 3
    assert paper_cot("soft", "trot", 0.5) is None and paper_cot("soft", "bound", 1.0) is None
    assert md.count(" | 1.41 |") == 2  # both trots at 1 m/s, beside Table 2's value
    assert md.count(f"| Trot | torque actions | {mixed} |") == 3 and md.count("| Trot | PD-target actions |") == 3
    twice = summary_table(collect([mixed, run], gaits={"trot"}))  # the same torque job under two roots
    assert twice.count(f"| Trot | torque actions | {run} |") == 3 and twice.count("| Trot | torque actions |") == 6


@pytest.mark.slow
def test_action_space_comparison_refuses_an_unknown_gait_and_an_empty_match(sweep, capsys):
    from analysis.action_space import main as compare

    with pytest.raises(SystemExit) as exc:
        compare([str(sweep), "--gaits", "trot,moonwalk"])
    assert exc.value.code == 2 and "unknown gaits ['moonwalk']" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        compare([str(sweep), "--constraints", "hard"])
    assert exc.value.code == 2 and "no evaluated job matches" in capsys.readouterr().err
    compare([str(sweep), "--gaits", "pace"])
    assert f"| Pace | PD-target actions | {sweep} |" in capsys.readouterr().out


def _expected_frames(mcap: Path, speed: float = 1.0) -> int:
    from analysis.render.animation import CLIP_S, FRAME_STEPS
    from gait_sweep.logs.mcap_log import episode_at, read_mcap

    _, _, steps = episode_at(read_mcap(mcap), speed)
    shown = [s for s in steps if s["time"] >= steps[-1]["time"] - CLIP_S]
    return len(shown[::FRAME_STEPS])


@pytest.mark.slow
def test_report_animates_each_jobs_episode_and_says_which_renderer(sweep):
    from PIL import Image

    rep = sweep / "report"
    info = json.loads((rep / "report.json").read_text())
    # every job at each of the paper's speeds (its eval.json holds 1, 2 and 3 m/s)
    n = 3 * len(GAITS)
    assert len(info["animations"]) == n and sum(info["animation_renderers"].values()) == n
    page, md = (rep / "report.html").read_text(), (rep / "report.md").read_text()
    assert page.count("data:image/gif;base64,") == n and "rendered from its eval.mcap" in page
    for gait, speed in ((g, v) for g in GAITS for v in (1, 2, 3)):
        gif = rep / f"anim_soft_pd_{gait}_s0_{speed}ms.gif"
        job = next(p for p in sweep.iterdir() if f"gait={gait}" in p.name)
        with Image.open(gif) as im:
            assert im.n_frames == _expected_frames(job / "eval.mcap", speed) and im.size == (320, 240 + 4 * 7 + 2)
        assert f"]({gif.name})" in md and gif.stat().st_size < 400_000


@pytest.mark.slow
def test_a_report_can_animate_as_mp4_with_the_frames_of_its_gifs(sweep, tmp_path):
    import imageio.v2 as imageio

    from analysis.render.animation import animate_all
    from analysis.report import build_report

    rep = build_report(sweep, tmp_path / "report", policies=False, animation_format="mp4")
    assert len(rep.animations) == 3 * len(GAITS) and all(p.suffix == ".mp4" for _, p in rep.animations)
    for gait, speed in ((g, v) for g in GAITS for v in (1, 2, 3)):
        mp4 = tmp_path / "report" / f"anim_soft_pd_{gait}_s0_{speed}ms.mp4"
        job = next(p for p in sweep.iterdir() if f"gait={gait}" in p.name)
        with imageio.get_reader(mp4) as reader:
            assert reader.count_frames() == _expected_frames(job / "eval.mcap", speed)
            assert reader.get_data(0).shape == (240 + 4 * 7 + 2, 320, 3)
    page = (tmp_path / "report" / "report.html").read_text()
    assert page.count("<video src='data:video/mp4;base64,") == 3 * len(GAITS)
    trot = next(p for p in sweep.iterdir() if "gait=trot" in p.name) / "eval.mcap"
    both = animate_all([(trot, tmp_path / "trot.gif"), (trot, tmp_path / "trot.mp4")], 1.0)
    assert both[tmp_path / "trot.gif"].renderer == both[tmp_path / "trot.mp4"].renderer
    assert (tmp_path / "trot.mp4").stat().st_size < (tmp_path / "trot.gif").stat().st_size / 2


@pytest.mark.slow
def test_clips_shared_over_two_renderer_processes_are_those_one_draws(sweep, tmp_path):
    from analysis.render.animation import animate_all

    logs = sorted(p / "eval.mcap" for p in sweep.iterdir() if (p / "eval.mcap").is_file())[:2]
    items = [(m, tmp_path / "two" / f"{k}_{v:g}.gif", None, v) for v in (1.0, 2.0) for k, m in enumerate(logs)]
    two = animate_all(items, workers=2)
    one = animate_all([(m, tmp_path / "one" / out.name, g, v) for m, out, g, v in items], workers=1)
    assert len(logs) == 2 and len(two) == len(one) == len(items)
    for m, out, _, v in items:
        assert two[out].frames == one[tmp_path / "one" / out.name].frames == _expected_frames(m, v)
        assert two[out].renderer == one[tmp_path / "one" / out.name].renderer
        assert out.read_bytes() == (tmp_path / "one" / out.name).read_bytes()


@pytest.mark.slow
def test_the_animation_benchmark_prints_both_ratios_measured_in_its_run(sweep, capsys):
    import re

    from gait_sweep.tools.bench import main as bench

    logs = sorted(str(p / "eval.mcap") for p in sweep.iterdir() if (p / "eval.mcap").is_file())[:2]
    bench(["--animations", *logs])
    out = capsys.readouterr().out
    assert re.search(r"read 2 logs: whole [\d.]+ s, for their clips [\d.]+ s: ratio [\d.]+", out)
    assert re.search(r"6 clips \((mujoco|matplotlib)\): one renderer process per speed [\d.]+ s, every speed at once "
                     r"over one process per CPU [\d.]+ s: ratio [\d.]+", out)


@pytest.mark.slow
@pytest.mark.parametrize("renderer", ["matplotlib", "mujoco"])
def test_both_renderers_write_the_expected_frames(sweep, tmp_path, renderer):
    from PIL import Image

    from analysis.render.animation import animate_all

    job = next(p for p in sweep.iterdir() if "gait=trot" in p.name)
    out = tmp_path / "a.gif"
    a = animate_all([(job / "eval.mcap", out)], 1.0, renderer)[out]
    if renderer == "mujoco" and a.renderer != "mujoco":
        pytest.skip("no OpenGL backend for MuJoCo here (MUJOCO_GL=egl failed): the matplotlib fallback drew it")
    assert a.renderer == renderer and a.frames == _expected_frames(job / "eval.mcap")
    with Image.open(out) as im:
        assert im.n_frames == a.frames
        assert np.std(np.asarray(im.convert("RGB"))) > 5  # not a blank canvas


def test_the_footfall_strip_shows_each_legs_stance_in_its_colour_and_the_frame():
    from analysis.render.animation import LEG_COLOURS, STRIP_LEGS, STRIP_ROW, footfall_strip

    contact = np.zeros((10, 4), dtype=bool)
    contact[:, 2] = True  # LH always down
    contact[5:, 1] = True  # RF down in the second half
    strip = footfall_strip(contact, frame=5, width=100)
    assert strip.shape == (4 * STRIP_ROW + 2, 100, 3)
    row = {leg: strip[2 + r * STRIP_ROW + 2] for r, leg in enumerate(STRIP_LEGS)}
    assert (row["LH"][:40] == LEG_COLOURS["LH"]).all() and (row["RH"][:40] == 255).all()
    assert (row["RF"][:45] == 255).all() and (row["RF"][60:] == LEG_COLOURS["RF"]).all()
    assert (strip[:, 54] == 0).all()  # the cursor, in the middle of frame 5's columns


@pytest.mark.slow
def test_an_animation_of_a_speed_never_logged_is_left_out(sweep, tmp_path):
    from analysis.render.animation import animate_all

    job = next(p for p in sweep.iterdir() if "gait=trot" in p.name)
    assert animate_all([(job / "eval.mcap", tmp_path / "x.gif")], 0.5, "matplotlib") == {}


@pytest.mark.slow
def test_figure_titles_fit_their_canvas_with_a_single_panel(sweep, tmp_path, monkeypatch):
    """The CoT figure of a one-setting sweep is one panel wide: its title must stay inside the canvas
    (in a browser it was cut off at the left)."""
    from analysis.load.results import episodes
    from analysis.render import figures

    drawn = []
    real_close = figures.plt.close
    monkeypatch.setattr(figures.plt, "close", lambda fig: (drawn.append(fig), real_close(fig)))
    from analysis.compute.cells import cells

    df = episodes(load_sweep(sweep))
    df = df.assign(cot=df["cot"].fillna(1.0), success=True, aborted=False)
    assert figures.cot_vs_speed(cells(None, df), df, tmp_path / "c.png", "signed") is not None
    fig = drawn[-1]
    fig.canvas.draw()
    titles = [t for t in fig.texts if t.get_text().startswith("Cost of Transport")]
    assert len(titles) == 1
    box = titles[0].get_window_extent()
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width, (box, fig.bbox)


@pytest.mark.slow
def test_a_speed_sweep_of_a_finished_sweep_reanalyses_from_mcap_and_reports(sweep, tmp_path):
    """`python -m gait_sweep.run.evaluate SWEEP eval=speed_sweep ...` on the finished sweep: result files of
    their own beside eval.json, equal when recomputed from their MCAP logs, and the report's section."""
    from analysis.compute.speedcurve import curves
    from analysis.load.results import episodes

    root = tmp_path / "grid"
    shutil.copytree(sweep, root)
    official = {p: p.read_bytes() for p in root.glob("*/eval.json")}
    args = [sys.executable, "-m", "gait_sweep.run.evaluate", str(root), "eval=speed_sweep", "eval.speeds=[0.5,1.0]",
            "eval.num_envs=2", "eval.duration_s=0.5", "eval.min_speed_fraction=0", "eval.physics_timestep=null"]
    r = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    stem = "eval_speed_sweep_speeds=0.5,1.0_num_envs=2_duration_s=0.5_min_speed_fraction=0_physics_timestep=null"
    assert sorted(p.parent.name for p in root.glob(f"*/{stem}.json")) == sorted(p.parent.name for p in official)
    assert {p: p.read_bytes() for p in root.glob("*/eval.json")} == official  # never over the official files
    result = json.loads(next(root.glob(f"*/{stem}.json")).read_text())
    assert [c["command"] for c in result["commands"]] == [[0.5, 0.0, 0.0], [1.0, 0.0, 0.0]]
    assert all(c["episodes"] == 2 for c in result["commands"])
    again = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and again.stdout.count(f"{stem}.json exists: skipped") == len(official)

    runs = load_sweep(root, stem)
    for energy in ("signed", "positive", "absolute"):
        logged = episodes(runs, energy=energy, source="mcap").sort_values(["job", "vx_cmd", "episode"])
        saved = episodes(runs, energy=energy, source="eval").sort_values(["job", "vx_cmd", "episode"])
        assert len(logged) == len(saved) == 2 * 2 * len(GAITS)
        np.testing.assert_allclose(logged["energy_j"], saved["energy_j"], rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(logged["cot"].astype(float), saved["cot"].astype(float), rtol=1e-6)
        assert list(logged["aborted"]) == list(saved["aborted"])
        assert list(logged["runs_gait"]) == list(saved["runs_gait"])  # both from the physics steps' contacts
    curve = curves(episodes(runs))
    assert len(curve) == 2 * len(GAITS) and set(curve["vx_cmd"]) == {0.5, 1.0}

    rep = build_report(root)
    md = (rep.out_dir / "report.md").read_text()
    assert "## CoT against speed (speed sweep)" in md and f"From {stem}.json of 2 of 2 jobs" in md
    assert "### Minimum-CoT speed per gait" in md and "### Crossovers" in md
    assert "Froude number v^2/(g h) with h = 0.56 m" in md and "| CoT there | Froude |" in md
    assert (rep.out_dir / "speed_curves.csv").is_file()
    assert any(p.name == "cot_speed_sweep.png" for _, p in rep.figures)


@pytest.mark.slow
def test_a_jobs_own_gait_label_reaches_every_table_and_latex_is_escaped(sweep, tmp_path):
    """gait.label (an override, or a user's --config-dir file) names the row; LaTeX's specials in it
    are escaped so tables.tex compiles."""
    import yaml

    labelled = tmp_path / "labelled"
    shutil.copytree(sweep, labelled, ignore=shutil.ignore_patterns("report*"))
    job = next(p for p in labelled.iterdir() if "gait=trot" in p.name)
    record = job / ".hydra" / "config.yaml"
    cfg = yaml.safe_load(record.read_text())
    cfg["gait"]["label"] = "Trot 50% & #1_b"
    record.write_text(yaml.safe_dump(cfg))
    build_report(labelled)
    assert "| Trot 50% & #1_b |" in (labelled / "report" / "tables.md").read_text()
    tex = (labelled / "report" / "tables.tex").read_text()
    assert "Trot 50\\% \\& \\#1\\_b &" in tex and "Trot 50% &" not in tex


@pytest.mark.slow
def test_a_truncated_event_file_is_named_in_the_report(sweep, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(sweep, damaged, ignore=shutil.ignore_patterns("report*"))
    job = next(p for p in damaged.iterdir() if "gait=trot" in p.name)
    events = next(p for p in job.glob("events.out.tfevents.*") if not p.name.endswith(".summary"))
    from analysis.load.sweep import tfrecord_damage

    assert tfrecord_damage(events) is None  # a whole file reads to its end
    events.write_bytes(events.read_bytes()[:-7])
    assert tfrecord_damage(events) is not None
    build_report(damaged)
    rep = json.loads((damaged / "report" / "report.json").read_text())
    assert any(events.name in p and "breaks off at byte" in p for p in rep["problems"])


@pytest.mark.slow
def test_a_job_still_running_is_named_as_running_not_unfinished(sweep, tmp_path):
    from gait_sweep.run.rundir import RunLock

    live = tmp_path / "live"
    shutil.copytree(sweep, live, ignore=shutil.ignore_patterns("report*"))
    job = next(p for p in live.iterdir() if "gait=trot" in p.name)
    (job / "eval.json").unlink()
    with RunLock(job):
        problem = next(j for j in load_sweep(live).jobs if j.dir == job).problem
    assert "the job is running (pid" in problem and "holds its lock" in problem
    assert "the job did not finish" in next(j for j in load_sweep(live).jobs if j.dir == job).problem


@pytest.mark.slow
def test_a_directory_whose_record_and_claim_disagree_is_named(sweep, tmp_path):
    edited = tmp_path / "edited"
    shutil.copytree(sweep, edited, ignore=shutil.ignore_patterns("report*"))
    job = next(p for p in edited.iterdir() if "gait=trot" in p.name)
    assert next(j for j in load_sweep(edited).jobs if j.dir == job).problem == ""
    record = json.loads((job / "run.json").read_text())
    (job / "run.json").write_text(json.dumps({**record, "config_hash": "0123456789abcdef"}))
    problem = next(j for j in load_sweep(edited).jobs if j.dir == job).problem
    assert "run.json claims config hash 0123456789abcdef" in problem and "may be of another config" in problem


@pytest.mark.slow
def test_report_html_renders_in_a_headless_browser(sweep, tmp_path):
    """report.html as a browser draws it: a page taller than one screen, not blank, whose text holds
    the report.md's headings (the page is the Markdown rendered)."""
    import shutil

    from PIL import Image

    browser = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if browser is None:
        pytest.skip("no headless browser here (chromium): apt-get install chromium")
    page, shot = sweep / "report" / "report.html", tmp_path / "shot.png"
    r = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        "--window-size=1280,4000", f"--screenshot={shot}", page.as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    img = np.asarray(Image.open(shot).convert("L"), dtype=float)
    rows = np.flatnonzero(img.min(axis=1) < 200)  # rows with something drawn on them
    assert img.std() > 10 and rows.size and rows[-1] > 1500
    md = (sweep / "report" / "report.md").read_text()
    page_text = html.unescape(re.sub(r"<[^>]+>", "", page.read_text()))  # the text a reader sees
    for heading in (line.lstrip("#").strip() for line in md.splitlines() if line.startswith("#")):
        assert re.sub(r"[`*]", "", heading) in page_text, heading


@pytest.mark.slow
def test_the_report_names_every_sittings_overrides(tmp_path):
    """A sweep resumed with another seed list: the report's configuration lists both command lines."""
    root = tmp_path / "resumed"
    common = ["train=smoke", "eval.duration_s=0.3", "eval.select.duration_s=0.2", f"hydra.sweep.dir={root}"]
    for seeds in ("0", "0,1"):
        r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", f"seed={seeds}", *common], cwd=tmp_path,
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-3000:]
    config = (root / "report" / "report.md").read_text().split("## Sweep configuration", 1)[1]
    assert "sitting 1 (" in config and "1 jobs): seed=0 train=smoke" in config
    assert "sitting 2 (" in config and "2 jobs): seed=0,1 train=smoke" in config


@pytest.mark.slow
def test_each_gait_keeps_one_colour_and_a_resume_is_found_where_its_event_file_begins(tmp_path):
    import time

    from torch.utils.tensorboard import SummaryWriter

    from analysis.load.trainlog import resume_points
    from analysis.render.figures import gait_colour

    rows = [gait_colour(g) for g in GAITS]
    assert len(set(rows)) == len(GAITS) and gait_colour("pace") == rows[GAITS.index("pace")]
    assert gait_colour("bound") == gait_colour("bound") and gait_colour("bound") not in rows
    from analysis.render.ramp import CHEAPEST, COMMAND

    assert {CHEAPEST, COMMAND}.isdisjoint(gait_colour(g) for g in [*GAITS, "bound", "all"])
    for steps in (range(0, 5), range(3, 7)):  # a first sitting, then one resumed from iteration 3
        w = SummaryWriter(str(tmp_path))
        for i in steps:
            w.add_scalar("Train/mean_reward", float(i), i)
            w.add_scalar("Train/mean_reward/time", float(i), i - steps[0])  # against seconds of this sitting
        w.close()
        time.sleep(1.1)  # event file names carry the second they were opened
    assert len(list(tmp_path.glob("events.out.tfevents.*"))) == 2 and resume_points(tmp_path) == [3]


@pytest.mark.slow
def test_a_kept_jobs_training_csv_gives_back_its_curves_and_resume_points(tmp_path, caplog):
    import time

    from torch.utils.tensorboard import SummaryWriter

    from analysis.load.trainlog import TRAINING_CSV, resume_points, save_training, scalars

    run, kept = tmp_path / "run", tmp_path / "kept"
    kept.mkdir()
    for sitting, steps in enumerate((range(0, 5), range(3, 7)), start=1):
        w = SummaryWriter(str(run), purge_step=steps[0] if sitting > 1 else None)  # as the trainer resumes
        for i in steps:
            w.add_scalar("Loss/value", sitting / (i + 1), i)
            w.add_scalar("Train/mean_reward/time", float(i), i - steps[0])
        w.add_scalar("eval/success", 1.0, steps[-1])
        w.close()
        time.sleep(1.1)
    assert save_training(run, kept) == kept / TRAINING_CSV
    back = scalars(kept)
    assert sorted(back) == ["Loss/value"]  # neither the wall-time tag nor the evaluation's point
    assert back["Loss/value"].index.tolist() == list(range(7))
    assert back["Loss/value"].to_numpy() == pytest.approx(scalars(run)["Loss/value"].to_numpy(), rel=1e-5)
    assert resume_points(kept) == resume_points(run) == [3]
    assert back["Loss/value"][4] == pytest.approx(2 / 5)  # the resumed sitting's value, not the first's
    assert "out of order" not in caplog.text  # the purge that keeps it is wanted, not worth a warning
    extended = tmp_path / "extended"  # a run extended from the kept job (train.extend_from): its curves go on
    extended.mkdir()
    (extended / TRAINING_CSV).write_text((kept / TRAINING_CSV).read_text())
    w = SummaryWriter(str(extended))
    for i in range(6, 9):
        w.add_scalar("Loss/value", 3 / (i + 1), i)
    w.close()
    assert scalars(extended)["Loss/value"].index.tolist() == list(range(9))
    assert scalars(extended)["Loss/value"][5] == pytest.approx(2 / 6)  # the kept curve's, up to the events
    assert scalars(extended)["Loss/value"][6] == pytest.approx(3 / 7)  # the events', where both have one
    assert resume_points(extended) == [3, 6]
    (tmp_path / "silent").mkdir()  # a run that logged nothing
    assert save_training(tmp_path / "silent", kept) is None


def test_trainlog_prints_a_tags_windowed_means_and_names_a_missing_run(tmp_path, capsys):
    from torch.utils.tensorboard import SummaryWriter

    from analysis.load.trainlog import main

    w = SummaryWriter(str(tmp_path / "run"))
    for i in range(20):
        w.add_scalar("Gait/pace/gait_match", i / 100, i)
        w.add_scalar("Gait/trot/gait_match", 0.5, i)
    w.close()
    assert main([str(tmp_path / "run"), "--tags", "Gait/*/gait_match", "--at", "10", "30", "--window", "2"]) == 0
    out = capsys.readouterr().out
    assert "Gait/pace/gait_match" in out and "it 10: 0.090" in out and "it 30: -" in out and "it 10: 0.500" in out
    assert main([str(tmp_path / "nope"), "--at", "1"]) == 2 and "no such run directory" in capsys.readouterr().err


def test_analysis_imports_no_simulation_module():
    """analysis/ reads logged runs and renders them: it imports neither the env nor training, selection
    or evaluation (what re-simulates checkpoints or launches trainings lives in studies/)."""
    import ast

    root = Path(__file__).resolve().parent.parent / "analysis"
    simulating = {"gait_sweep.sim.env", "gait_sweep.run.train", "gait_sweep.run.evaluation", "gait_sweep.run.evaluate",
                  "gait_sweep.run.selection"}
    offenders = {}
    for path in sorted(root.rglob("*.py")):
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
        if names & simulating:
            offenders[str(path.relative_to(root))] = sorted(names & simulating)
    assert offenders == {}, offenders
    assert not (root / "study.py").exists() and not (root / "selection_check.py").exists()


def test_a_missing_job_is_named_by_the_config_it_would_have_run_with():
    """A job the multirun asked for but never started is placed by its composed config, the sweep's
    experiment included (here torque output and a trot, which no override names)."""
    from analysis.load.sweep import Missing, expected_jobs
    from gait_sweep.config import STUDIES_SEARCHPATH as SEARCHPATH

    multirun = {"hydra": {"overrides": {"task": ["+experiment=torque_levers", "env.command.resample_s=[3.0,7.0]"],
                                        "hydra": [SEARCHPATH, "hydra/launcher=parallel"]},
                          "sweeper": {"params": {"seed": "0,1,2"}}}}
    jobs, task = expected_jobs(multirun)
    assert [combo["seed"] for combo, _ in jobs] == ["0", "1", "2"] and task == multirun["hydra"]["overrides"]["task"]
    combo, composed = jobs[1]
    assert "experiment" not in combo and "+experiment=torque_levers" in composed
    missing = Missing(combo, "job directory absent", composed)
    assert (missing.gait, missing.mode, missing.action) == ("trot", "soft", "torque")
    assert missing.config.env.command.resample_s == [3.0, 7.0] and missing.config.seed == 1
    bare = Missing({"gait": "pace", "constraints": "hard"}, "job directory absent")
    assert (bare.gait, bare.mode, bare.action) == ("pace", "hard", "pd")  # conf/config.yaml's defaults


def test_settings_that_name_no_job_never_make_a_finished_job_missing(tmp_path):
    """Jobs run before a sweep was resumed with its own thread counts (settings left out of a job
    directory's name) are still the jobs its multirun.yaml now asks for, and a value is expected as
    Hydra's sweeper records it (`analysis_report=false` as False)."""
    from analysis.load.sweep import expected_jobs, load_sweep

    task = ["+experiment=laptop", "control=torque", "constraints=hard", "seed=2", "gait=none", "torch_threads=2",
            "env.nthread=2", "analysis_report=false"]
    (tmp_path / "multirun.yaml").write_text(yaml.safe_dump({"hydra": {"overrides": {"task": task}}}))
    job = tmp_path / "constraints=hard,control=torque,gait=none,seed=2" / ".hydra"
    job.mkdir(parents=True)
    (job / "config.yaml").write_text("seed: 2\n")
    (job / "overrides.yaml").write_text(yaml.safe_dump(task[1:5]))  # run before the resume's thread counts
    [(combo, composed)] = expected_jobs({"hydra": {"overrides": {"task": task}}})[0]
    assert combo == {"control": "torque", "constraints": "hard", "seed": "2", "gait": "none"}
    assert composed == [*task[:-1], "analysis_report=False"]
    assert load_sweep(tmp_path).missing == []
    # a value Hydra's sweeper rewrites is expected as the job records it
    [(combo, _), _] = expected_jobs({"hydra": {"overrides": {"task": ["eval.min_distance_m=1e-3",
                                                                       "ppo.mixed_precision=true", "seed=0,1"]}}})[0]
    assert combo == {"eval.min_distance_m": "0.001", "ppo.mixed_precision": "True", "seed": "0"}


def test_an_evaluations_file_stem_names_what_differs_from_the_official_one():
    """One naming rule (rundir.evaluation_stem) for what `evaluate` writes and what the report looks for."""
    from analysis.report import SPEED_SWEEP
    from gait_sweep.run.rundir import evaluation_stem

    assert evaluation_stem() == "eval"
    assert evaluation_stem(Path("run/model_300.pt")) == "eval_model_300" and evaluation_stem(duration=3.0) == "eval_3s"
    assert evaluation_stem(overrides=["eval=speed_sweep", "eval.num_envs=1"]) == "eval_speed_sweep_num_envs=1"
    assert evaluation_stem(overrides=["gait=bound"]) == "eval_gait_bound" and SPEED_SWEEP == "eval_speed_sweep"
    assert evaluation_stem(overrides=["eval.speeds=[0.5, 1.0]"]) == "eval_speeds=0.5,1.0"  # brackets, spaces dropped


def test_a_study_sweep_recorded_before_the_studies_left_conf_still_places_its_missing_jobs(tmp_path):
    """A multirun of +experiment=study from before studies/conf held it recorded no search path: its
    missing jobs compose with the studies' one, and a config that cannot be composed at all is None,
    not a traceback."""
    from analysis.load.sweep import Missing, expected_jobs
    from gait_sweep.config import STUDIES_SEARCHPATH

    old = {"hydra": {"overrides": {"task": ["+experiment=study"], "hydra": ["hydra/launcher=parallel"]},
                     "sweeper": {"params": {"seed": "0,1"}}}}
    (combo, composed), _ = expected_jobs(old)[0]
    assert composed[0] == STUDIES_SEARCHPATH and combo == {"seed": "0"}
    missing = Missing(combo, "job directory absent", composed)
    assert (missing.gait, missing.mode, missing.config.train.max_iterations) == ("pace", "soft", 200)
    lost = Missing({"gait": "trot"}, "job directory absent", ["+experiment=no_such_experiment"])
    assert lost.config is None and lost.gait == "trot"
