"""The learning-quality study runner on a real tiny row: both seeds train, select and evaluate, and
the table reads their TensorBoard curves and eval.json back."""

from __future__ import annotations

import pytest

from gait_sweep.config import STUDIES_SEARCHPATH as SEARCHPATH
from studies.study import SUITES, main, seed_results, summary, table

TINY = ("train=smoke", "eval.duration_s=0.4", "eval.select.duration_s=0.2", "train.log_envs=0", "eval.mcap=false")


@pytest.mark.parametrize("suite", sorted(SUITES))
def test_rows_are_unique_and_baseline_first(suite):
    rows = SUITES[suite].rows
    names = [r.name for r in rows]
    assert names[0] == "baseline" and rows[0].overrides == () and len(set(names)) == len(names)


@pytest.mark.slow
def test_a_row_runs_both_seeds_and_tabulates(tmp_path, capsys):
    row = next(r for r in SUITES["gait"].rows if r.name == "heading")
    main([str(tmp_path), "--only", "heading", *TINY])
    results = seed_results(tmp_path, row)
    assert [r.seed for r in results] == [0, 1]
    for r in results:
        assert r.commands == 3 and 0 <= r.ran_10s <= 3 and r.match_1 is not None and 0.0 <= r.match_1 <= 1.0
        assert r.vel_err is not None and r.minutes is not None and r.chosen.startswith("model_")
    md = table(tmp_path, [row])
    assert md.count("| heading |") == 2 and summary(tmp_path, [row]).count("| heading |") == 1
    assert "| heading |" in capsys.readouterr().out

    from matplotlib.image import imread

    from analysis.studycurves import curves_figure

    png = curves_figure([tmp_path / "heading", tmp_path / "not_run"], tmp_path / "curves.png", "tiny")
    height, width = imread(png).shape[:2]
    assert 2 < width / height < 3  # two panels (episode length, velocity error): a PD row logs no schedule
    assert curves_figure([tmp_path / "not_run"], tmp_path / "none.png", "tiny") is None

    from analysis.studycurves import main as curves_main

    curves_main([str(tmp_path / "heading"), "--out", str(tmp_path / "cli.png")])
    assert imread(tmp_path / "cli.png").shape == imread(png).shape
    with pytest.raises(SystemExit) as exc:
        curves_main([str(tmp_path / "not_run"), "--out", str(tmp_path / "x.png")])
    assert exc.value.code == 2 and "not a directory" in capsys.readouterr().err and not (tmp_path / "x.png").exists()


@pytest.mark.slow
def test_a_queue_runs_every_row_and_seed_as_its_own_job_into_the_rows_sweep(tmp_path, capsys):
    rows = [r for r in SUITES["gait"].rows if r.name in ("baseline", "heading")]
    main([str(tmp_path), "--only", "baseline,heading", "--seeds", "0,2,1", "--workers", "2", *TINY])
    for row in rows:
        assert [r.seed for r in seed_results(tmp_path, row)] == [0, 1, 2]
        assert sorted(p.name for p in tmp_path.glob(f"{row.name}.seed*.log")) == [
            f"{row.name}.seed{s}.log" for s in (0, 1, 2)]
    assert summary(tmp_path, rows).count("| 3 |") == 2  # three seeds in each row's line
    main([str(tmp_path), "--only", "heading", "--seeds", "0", *TINY])  # done: skipped, not retrained
    assert "skip" in (tmp_path / "heading.seed0.log").read_text().lower()


def test_unknown_row_is_refused_before_anything_runs(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(tmp_path), "--only", "baseline,warp_drive"])
    assert exc.value.code == 2 and "warp_drive" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_every_torque_row_composes_and_its_schedules_end_before_training(compose):
    from studies.study import SUITES as suites

    for row in suites["torque"].rows:
        cfg = compose([SEARCHPATH, "+experiment=torque_study", *row.overrides])
        assert cfg.control.mode == "torque" and cfg.gait.name == "trot"
        assert cfg.control.prior.beta(cfg.train.max_iterations - 1) == 0.0
        assert cfg.control.torque_limit.fraction(cfg.train.max_iterations - 1) == 1.0


@pytest.mark.slow
def test_every_torque_lever_row_composes_at_the_default_budget(compose):
    for row in SUITES["torque_levers"].rows:
        cfg = compose([SEARCHPATH, "+experiment=torque_levers", *row.overrides])
        assert cfg.control.mode == "torque" and cfg.gait.name == "trot"
        assert cfg.reward.name == ("paper" if row.name.endswith("paper_reward") else "tuned_torque")
        assert cfg.train.max_iterations >= 650 and cfg.control.prior.beta(cfg.train.max_iterations - 1) == 0.0
        assert cfg.control.torque_limit.fraction(cfg.train.max_iterations - 1) == 1.0
    resample = next(r for r in SUITES["torque_levers"].rows if r.name == "resample")
    assert compose([SEARCHPATH, "+experiment=torque_levers", *resample.overrides]).env.command.resample_s == [3.0, 7.0]


def test_unknown_torque_row_names_the_suite(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(tmp_path), "--suite", "torque", "--only", "heading"])
    assert exc.value.code == 2 and "unknown torque study rows ['heading']" in capsys.readouterr().err


def test_walk_threshold_and_episode_lengths_are_in_seconds_at_any_policy_rate(compose):
    import pandas as pd

    from analysis.load.sweep import Job
    from studies.study import WALK_S, _first_reaching, _seconds

    steps = pd.Series([10.0, 200.0, 260.0, 240.0, 600.0], index=[0, 1, 2, 3, 4])  # mean steps per episode
    at_50hz = Job(dir=None, overrides={}, config=compose(["env.timestep=0.01", "env.decimation=2"]))
    at_100hz = Job(dir=None, overrides={}, config=compose(["env.timestep=0.01", "env.decimation=1"]))
    assert WALK_S == 5.0
    assert _first_reaching(at_50hz, {"Train/mean_episode_length": steps}, WALK_S) == 2  # 260 x 0.02 s
    assert _first_reaching(at_100hz, {"Train/mean_episode_length": steps}, WALK_S) == 4  # 600 x 0.01 s
    assert _first_reaching(at_50hz, {"Train/mean_episode_length": steps}, 20.0) is None
    assert _first_reaching(at_50hz, {}, WALK_S) is None
    assert _seconds(500.0, at_50hz) == pytest.approx(10.0) and _seconds(500.0, at_100hz) == pytest.approx(5.0)
    assert _seconds(None, at_50hz) is None


def test_a_resumed_runs_sittings_are_told_apart_by_the_event_files_writer(tmp_path):
    import os

    from studies.study import sittings

    def events(name: str, mtime: float) -> None:
        f = tmp_path / name
        f.write_bytes(b"")
        os.utime(f, (mtime, mtime))

    events("events.out.tfevents.1000.vm.host.21443.0", 1010.0)  # first start, killed 10 s in
    events("events.out.tfevents.5000.vm.host.22936.0", 5001.0)  # the resumed process: two writers
    events("events.out.tfevents.5002.vm.host.22936.1", 5900.0)
    events("events.out.tfevents.5950.vm.host.22936.2.summary", 5960.0)
    events("notes.txt", 9999.0)
    assert sittings(tmp_path) == [(1000.0, 1010.0), (5000.0, 5960.0)]
