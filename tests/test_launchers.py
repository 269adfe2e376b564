"""Scale-out through Hydra launcher plugins: a tiny 2-job sweep through joblib and through
submitit_local (the code path of SLURM), and the cluster presets compose."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gait_sweep.logs.mcap_log import read_mcap
from gait_sweep.run.resources import LOKY_WORKER_REPLACED, cpu_share


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["parallel", "processes"])
def test_two_job_sweep_through_a_launcher(tmp_path, launcher):
    root = tmp_path / "sweep"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", f"hydra/launcher={launcher}", "gait=trot,pace",
                        "train=smoke", "eval.duration_s=0.3", "eval.select.duration_s=0.2",
                        f"hydra.sweep.dir={root}"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    jobs = sorted(p.name for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    # thread settings do not name the directories: the same sweep on another launcher finds them again
    common = "eval.duration_s=0.3,eval.select.duration_s=0.2"
    assert jobs == [f"{common},gait=pace,train=smoke", f"{common},gait=trot,train=smoke", "report"]
    for job in jobs[:2]:
        for name in ("done.json", "eval.json", "eval.mcap", "train.mcap", "selection.json"):
            assert (root / job / name).is_file(), (job, name)
    assert (root / "report" / "report.html").is_file()
    # automatic thread counts: each of the 2 side-by-side jobs got its share, joblib's n_jobs=2 or
    # submitit's two local processes, which start together
    share = cpu_share(2)
    for job in jobs[:2]:
        cfg = json.loads(read_mcap(root / job / "train.mcap").metadata["gait_sweep.config"]["json"])
        assert cfg["torch_threads"] == share and cfg["env"]["nthread"] == share, job


@pytest.mark.parametrize("launcher, target", [
    ("slurm", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"),
    ("processes", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher"),
    ("parallel", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
])
@pytest.mark.slow
def test_launcher_presets_compose(tmp_path, launcher, target):
    r = subprocess.run([sys.executable, "-m", "gait_sweep", f"hydra/launcher={launcher}",
                        "hydra.launcher.partition=gpu" if launcher == "slurm" else "seed=0",
                        "--cfg", "hydra", "-p", "hydra.launcher"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"_target_: {target}" in r.stdout
    if launcher == "slurm":
        assert "partition: gpu" in r.stdout and "gpus_per_node: 1" in r.stdout


@pytest.mark.slow
def test_a_killed_parallel_sweep_leaves_no_orphan_workers(tmp_path):
    import os
    import signal
    import time

    root = tmp_path / "sweep"
    p = subprocess.Popen([sys.executable, "-m", "gait_sweep", "-m", "hydra/launcher=parallel", "gait=trot,pace",
                          "train=smoke", "train.max_iterations=2000", "train.save_interval=500",
                          "evaluate_after_training=false", f"hydra.sweep.dir={root}"], cwd=tmp_path,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers = []
    deadline = time.time() + 120
    while len(workers) < 2 and time.time() < deadline:
        workers = [int(f.read_text().split()[1]) for f in root.glob("*/lock") if f.read_text().strip()]
        time.sleep(0.2)
    assert len(workers) == 2, "the two jobs never started"
    os.kill(p.pid, signal.SIGKILL)  # the sweep's parent only, as a crash or an OOM kill would
    p.wait(timeout=30)

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return not Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"

    deadline = time.time() + 30
    while any(alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.2)
    assert not any(alive(w) for w in workers), "a worker trained on after its sweep was killed"


@pytest.mark.slow
def test_a_one_job_sweep_outlives_the_shell_that_started_it(tmp_path):
    """One job at a time runs in the sweep's own process, which must not die with its parent (a worker's
    guard against orphans): started from a shell that exits once the job holds its lock, it trains to
    its end."""
    import shlex
    import time

    root = tmp_path / "sweep"
    cmd = shlex.join([sys.executable, "-m", "gait_sweep", "-m", "hydra/launcher=parallel", "hydra.launcher.n_jobs=1",
                      "gait=trot", "train=smoke", "train.max_iterations=60", "evaluate_after_training=false",
                      "analysis_report=false", f"hydra.sweep.dir={root}"])
    shell = subprocess.run(["sh", "-c", f'{cmd} > {tmp_path}/log 2>&1 &\necho $!\n'
                                        f'until [ -s {root}/*/lock ]; do sleep 0.2; done'],
                           cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert shell.returncode == 0  # the shell has exited, with the job under way
    sweep = int(shell.stdout.split()[0])
    deadline = time.time() + 300
    while not list(root.glob("*/done.json")) and Path(f"/proc/{sweep}").exists() and time.time() < deadline:
        time.sleep(0.5)
    assert list(root.glob("*/done.json")), (tmp_path / "log").read_text()[-2000:]


@pytest.mark.slow
@pytest.mark.parametrize("stop", ["sigterm", "ctrl-c"])
def test_a_parallel_sweep_stopped_by_sigterm_checkpoints_its_running_jobs_and_resumes(tmp_path, stop):
    """SIGTERM to the sweep's own process, or Ctrl-C in its terminal (SIGINT to its whole process group),
    goes on to its workers' jobs: each checkpoints the iteration it is in and returns, no other job
    starts, no report is built, and the sweep ends in one line (where joblib, losing a worker or taking
    the KeyboardInterrupt, had killed the others mid-iteration and printed a traceback)."""
    import os
    import signal
    import time

    root = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "gait_sweep", "-m", "hydra/launcher=parallel", "gait=trot,pace,canter",
           "train=smoke", "train.max_iterations=3000", "train.save_interval=1000", "evaluate_after_training=false",
           f"hydra.sweep.dir={root}"]
    p = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)  # its own process group, as a terminal's foreground job
    deadline = time.time() + 120
    while len(list(root.glob("*/model_0.pt"))) < 2 and time.time() < deadline and p.poll() is None:
        time.sleep(0.2)
    time.sleep(3.0)  # iterations past the only checkpoint the save interval makes
    assert p.poll() is None, "the sweep ended before it was signalled"
    if stop == "sigterm":
        p.send_signal(signal.SIGTERM)
    else:
        os.killpg(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=180)
    name = "SIGTERM" if stop == "sigterm" else "SIGINT"
    assert p.returncode == 128 + signal.Signals[name], err[-2000:]
    assert err.splitlines()[-1] == (f"sweep stopped ({name}): 2 running job(s) checkpointed where they were; "
                                    "the same command resumes"), err[-3000:]
    assert "Traceback" not in err and "warn" not in err and err.count("interrupted (SIGTERM)") == 2, err[-3000:]
    saved = {}
    for job in root.glob("gait=*"):
        its = sorted(int(c.stem.split("_")[1]) for c in job.glob("model_*.pt"))
        assert its[0] == 0 and len(its) == 2 and its[1] > 0, its
        saved[job.name] = its[1]
    assert len(saved) == 2 and not list(root.glob("gait=canter*"))  # the third job never started
    assert not (root / "report").exists() and not (root / "stopping").exists()
    again = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = ""
    while seen.count("resuming from") < 2 and again.poll() is None:
        seen += again.stdout.readline()
    again.send_signal(signal.SIGTERM)
    again.communicate(timeout=180)
    assert all(f"resuming from model_{it}.pt" in seen for it in saved.values()), seen[-2000:]


LOKY_SCRIPT = """
import sys, time
from joblib import Parallel, delayed
if sys.argv[1] == "sweep":
    from gait_sweep.run.resources import expect_worker_replacement
    expect_worker_replacement()

def job(i):
    if not hasattr(sys, "_calls"):  # a worker's first task: loky measures its memory after it
        sys._calls = []
        return i
    sys._calls.append(bytearray(b"x") * 400_000_000)  # kept, as a training job's buffers are
    time.sleep(1.2)  # past loky's second between two memory checks
    return i

print(sum(Parallel(n_jobs=2, backend="loky")(delayed(job)(i) for i in range(8))))
"""


@pytest.mark.slow
def test_a_worker_replaced_after_a_job_that_grew_is_no_warning_in_a_sweep():
    """loky ends a worker whose memory grew by 300 MB over a task and warns that a worker stopped;
    every job still runs. A joblib sweep's own process expects it and keeps the warning out."""
    runs = {mode: subprocess.run([sys.executable, "-c", LOKY_SCRIPT, mode], capture_output=True, text=True,
                                 timeout=180) for mode in ("plain", "sweep")}
    for r in runs.values():
        assert r.returncode == 0 and r.stdout.split() == ["28"], r.stderr[-2000:]
    assert LOKY_WORKER_REPLACED in runs["plain"].stderr  # loky's own words, which the filter names
    assert "A worker stopped" not in runs["sweep"].stderr, runs["sweep"].stderr[-2000:]
