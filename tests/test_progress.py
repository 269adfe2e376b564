"""The sweep's progress line: counts by status, and an ETA from the pace of the jobs trained so far."""

from gait_sweep.run.progress import JobEnd, job_ended, progress_line


def _end(status: str, ended: float, start: float = 1000.0) -> JobEnd:
    return JobEnd(sweep_start=start, job=f"job{ended}", status=status, wall_s=0.0, ended=ended)


def test_the_eta_comes_from_the_trained_jobs_pace_and_skips_cost_nothing():
    ends = [_end("skipped", 1001.0), _end("finished", 1600.0), _end("failed", 2200.0)]
    # 1200 s for 2 trained jobs: 600 s each, 3 of 6 left
    assert progress_line(ends, 6, now=2200.0) == ("sweep: job 3 of 6 done (1 finished, 1 skipped, 1 failed), "
                                                  "ETA 30 min at this sweep's pace")
    assert progress_line(ends[:1], 6, now=1001.0) == "sweep: job 1 of 6 done (0 finished, 1 skipped, 0 failed)"
    assert progress_line(ends, 3, now=2200.0).endswith("1 failed)")  # nothing left: no ETA
    assert progress_line(ends, None, now=2200.0).startswith("sweep: job 3 done")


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
    assert "1 refused, 1 interrupted" in progress_line(ends, 4, now=1700.0)
    code, line = sweep_verdict([_end("finished", 1.0), _end("refused", 2.0)])
    assert code == 1 and "1 refused" in line
    assert sweep_verdict([_end("finished", 1.0), _end("skipped", 2.0)]) == (0, "")
