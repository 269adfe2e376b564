"""The sweep's progress line: counts by status, and the time left as `gait-sweep status` prices it."""

import json

from gait_sweep.run.progress import JobEnd, job_ended, progress_line


def _end(status: str, ended: float, start: float = 1000.0) -> JobEnd:
    return JobEnd(sweep_start=start, job=f"job{ended}", status=status, wall_s=0.0, ended=ended)


def test_the_line_counts_each_status_and_says_the_time_left_while_jobs_remain():
    ends = [_end("skipped", 1001.0), _end("finished", 1600.0), _end("failed", 2200.0)]
    assert progress_line(ends, 6, 0.5) == ("sweep: job 3 of 6 done (1 finished, 1 skipped, 1 failed), "
                                           "about 0.5 h left (gait-sweep status)")
    assert progress_line(ends[:1], 6) == "sweep: job 1 of 6 done (0 finished, 1 skipped, 0 failed)"  # unpriced
    assert progress_line(ends, 3, 0.5).endswith("1 failed)")  # nothing left
    assert progress_line(ends, None).startswith("sweep: job 3 done")


def test_the_time_left_counts_a_resumed_job_by_what_it_still_trains(tmp_path, monkeypatch):
    """Two of four jobs at a time: one finished in 1200 s, one resumed from half its iterations, two
    not started: 2.5 jobs' work at 20 min, over 2, is 25 min, however long the sitting has been paused."""
    (tmp_path / "multirun.yaml").write_text("""hydra:
  sweep: {subdir: '${hydra.job.override_dirname}'}
  launcher: {n_jobs: 2}
  sweeper: {params: {seed: '0,1,2,3'}}
  overrides: {task: []}
  job: {config: {override_dirname: {kv_sep: '=', item_sep: ',', exclude_keys: []}}}
""")
    for seed, saved in ((0, 9), (1, 4)):
        job = tmp_path / f"seed={seed}"
        (job / ".hydra").mkdir(parents=True)
        (job / ".hydra" / "config.yaml").write_text("train:\n  max_iterations: 10\n")
        (job / f"model_{saved}.pt").write_bytes(b"weights")
    (tmp_path / "seed=0" / "done.json").write_text("{}")
    monkeypatch.setenv("GAIT_SWEEP_SWEEP_JOBS", "4")
    monkeypatch.setenv("GAIT_SWEEP_SWEEP_START", "5.0")
    line = job_ended(tmp_path, "seed=0", "finished", 1200.0)
    assert line == "sweep: job 1 of 4 done (1 finished, 0 skipped, 0 failed), about 0.4 h left (gait-sweep status)"
    (tmp_path / "multirun.yaml").write_text("hydra: [unclosed\n")  # a damaged record costs the estimate only
    assert job_ended(tmp_path, "seed=1", "interrupted", 10.0).endswith("1 interrupted)")
    assert [json.loads(x)["status"] for x in (tmp_path / "progress.jsonl").read_text().splitlines()] == [
        "finished", "interrupted"]


def test_jobs_of_an_earlier_run_of_the_sweep_are_not_counted(tmp_path, monkeypatch):
    monkeypatch.setenv("GAIT_SWEEP_SWEEP_JOBS", "2")
    monkeypatch.setenv("GAIT_SWEEP_SWEEP_START", "5.0")
    assert job_ended(tmp_path, "a", "finished", 3.0).startswith("sweep: job 1 of 2 done (1 finished")
    monkeypatch.setenv("GAIT_SWEEP_SWEEP_START", "9.0")  # the same sweep command again
    assert job_ended(tmp_path, "a", "skipped", 0.1).startswith("sweep: job 1 of 2 done (0 finished, 1 skipped")
    assert len((tmp_path / "progress.jsonl").read_text().splitlines()) == 2


def test_refused_and_interrupted_jobs_are_named_when_they_occur_and_fail_the_sweep():
    from gait_sweep.run.progress import sweep_verdict

    ends = [_end("finished", 1600.0), _end("refused", 1601.0), _end("interrupted", 1700.0)]
    assert "1 refused, 1 interrupted" in progress_line(ends, 4)
    code, line = sweep_verdict([_end("finished", 1.0), _end("refused", 2.0)])
    assert code == 1 and "1 refused" in line
    assert sweep_verdict([_end("finished", 1.0), _end("skipped", 2.0)]) == (0, "")
