"""Hostile and clumsy inputs: one process per run directory, non-finite and out-of-range values, an
impossible budget and unphysical robot numbers all refused with the file and field named, before
anything is trained or the run directory is touched."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import named_source

from gait_sweep.config import CONF_DIR, ConfigError, load_robot
from gait_sweep.run.rundir import RunDirBusy, RunLock


def _run(tmp_path: Path, out: Path, *overrides: str, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gait_sweep", "evaluate_after_training=false",
                           f"hydra.run.dir={out}", *overrides], cwd=tmp_path, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.slow
def test_a_run_directory_has_one_owner_and_a_dead_owner_frees_it(tmp_path):
    out = tmp_path / "run"
    budget = ("train=smoke", "train.max_iterations=200", "train.save_interval=5")
    first = subprocess.Popen([sys.executable, "-m", "gait_sweep", *budget,
                              "evaluate_after_training=false", f"hydra.run.dir={out}"], cwd=tmp_path,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while not list(out.glob("model_*.pt")) and time.time() < deadline:
            time.sleep(0.2)
        assert list(out.glob("model_*.pt")), "the first run never started training"
        second = _run(tmp_path, out, *budget)
        assert second.returncode == 2 and f"in use by pid {first.pid}" in second.stderr
        first.kill()
        first.wait(timeout=60)
        # killed: the OS released its lock, so the same command takes the directory over and resumes
        third = _run(tmp_path, out, *budget, timeout=600)
        assert third.returncode == 0 and "resuming from" in third.stdout, third.stderr[-2000:]
    finally:
        if first.poll() is None:
            first.kill()


@pytest.mark.slow
def test_the_lock_is_exclusive_within_one_machine(tmp_path):
    with RunLock(tmp_path):
        code = ("import sys; from gait_sweep.run.rundir import RunLock, RunDirBusy\n"
                f"try:\n    RunLock({str(tmp_path)!r}).__enter__()\nexcept RunDirBusy as e:\n    print(e); sys.exit(3)")
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert r.returncode == 3 and "in use by pid" in r.stdout
    with RunLock(tmp_path):  # released on exit: free again
        pass
    with pytest.raises(RunDirBusy), RunLock(tmp_path), RunLock(tmp_path):
        pass


@pytest.mark.parametrize("override, file, message", [
    ("reward.weights.lin_vel=inf", "reward/tuned.yaml", "reward.weights.lin_vel: must be a finite number"),
    ("reward.constants.c_tau=inf", "reward/tuned.yaml", "reward.constants.c_tau: must be a finite number"),
    ("reward.constants.c_tau=nan", "reward/tuned.yaml", "reward.constants.c_tau: must be a finite number"),
    ("env.command.vx=[0.0,inf]", "env/flat.yaml", "env.command.vx[1]: must be a finite number"),
    ("env.command.vx=[nan,1.0]", "env/flat.yaml", "env.command.vx[0]: must be a finite number"),
    ("ppo.learning_rate=nan", "ppo/paper.yaml", "ppo.learning_rate: must be a finite number"),
    ("seed=-1", "the composed config", "seed: must be in [0, 2^32)"),
    ("seed=4294967296", "the composed config", "seed: must be in [0, 2^32)"),
])
def test_non_finite_and_out_of_range_values_are_refused_naming_the_field(compose, override, file, message):
    with pytest.raises(ConfigError) as err:
        compose([override])
    assert message in str(err.value) and named_source([override], file, message) in str(err.value)


@pytest.mark.slow
def test_an_impossible_budget_is_refused_before_the_directory_is_claimed(tmp_path):
    out = tmp_path / "run"
    r = _run(tmp_path, out, "train.num_envs=100000000")
    assert r.returncode == 2 and "train.num_envs: 100000000 envs" in r.stderr and "GiB" in r.stderr
    assert not (out / "run.json").exists() and not (out / ".hydra").exists()


def _robot_with(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load((CONF_DIR / "robot" / "anymal_c.yaml").read_text())
    edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(total_mass=-1.0), "robot.total_mass: must be > 0"),
    (lambda d: d.update(total_mass=50.0), "robot.total_mass: 50.0 kg, but the base and links add up to"),
    (lambda d: d["legs"]["LF"]["HFE"].update(link_mass=float("nan")), "robot.legs.LF.HFE.link_mass: must be a finite"),
    (lambda d: d["legs"]["RH"]["KFE"]["link_inertia"].update(ixx=0.0, iyy=0.0, izz=0.0, ixy=0.0, ixz=0.0, iyz=0.0),
     "robot.legs.RH.KFE.link_inertia: not positive definite"),
    (lambda d: d["legs"]["LH"]["HAA"]["link_inertia"].update(ixx=-0.01), "robot.legs.LH.HAA.link_inertia: not positive"),
    (lambda d: d["base"]["inertia"].update(ixx=0.01, iyy=0.01, izz=1.0), "robot.base.inertia: principal moments"),
])
def test_unphysical_robot_numbers_are_refused_naming_file_and_field(tmp_path, edit, message):
    path = _robot_with(tmp_path, edit)
    with pytest.raises(ConfigError) as err:
        load_robot(path)
    assert str(path) in str(err.value) and message in str(err.value)


def test_a_checkpoint_of_another_config_is_refused_with_both_sizes(compose, tmp_path):
    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.train import CheckpointError, make_runner

    trot = compose(["train=smoke", "gait=trot"])
    runner, env = make_runner(trot, tmp_path)
    runner.save(str(tmp_path / "model_0.pt"))
    env.close()
    with pytest.raises(CheckpointError) as err:
        evaluate_checkpoint(compose(["train=smoke", "gait=none"]), tmp_path / "model_0.pt", duration_s=0.1)
    assert "takes 63 observations, but this config's env gives 54 (gait=none" in str(err.value)


@pytest.mark.slow
def test_selection_skips_a_truncated_checkpoint_and_says_so(compose, tmp_path, capsys):
    from gait_sweep.run.rundir import read_selection
    from gait_sweep.run.selection import print_selection, select_checkpoint
    from gait_sweep.run.train import train

    cfg = compose(["train=smoke", "train.log_envs=0", "eval.select.duration_s=0.1"])
    train(cfg, tmp_path)
    data = (tmp_path / "model_1.pt").read_bytes()
    (tmp_path / "model_1.pt").write_bytes(data[: len(data) // 2])
    selection = select_checkpoint(cfg, tmp_path)
    assert selection.chosen == "model_0.pt" and len(selection.skipped) == 1 and "model_1.pt" in selection.skipped[0]
    assert read_selection(tmp_path) == selection
    print_selection(selection)
    assert "skipped" in capsys.readouterr().out


def test_a_malformed_selection_names_its_file(tmp_path):
    from gait_sweep.run.outcome import OutcomeError
    from gait_sweep.run.rundir import chosen_checkpoint

    (tmp_path / "selection.json").write_text('{"criterion": "score", "chos')
    with pytest.raises(OutcomeError, match="selection.json: not valid JSON"):
        chosen_checkpoint(tmp_path)
    (tmp_path / "selection.json").write_text('{"criterion": "score"}')
    with pytest.raises(OutcomeError, match="selection.json: missing key 'duration_s'"):
        chosen_checkpoint(tmp_path)


def test_a_checkpoint_appears_only_after_the_training_log_is_on_disk(compose, tmp_path):
    from gait_sweep.run.train import make_runner

    runner, env = make_runner(compose(["train=smoke"]), tmp_path)
    seen = []
    runner.on_save = (lambda: seen.append((tmp_path / "model_7.pt").exists()),)
    runner.save(str(tmp_path / "model_7.pt"))
    env.close()
    assert seen == [False] and (tmp_path / "model_7.pt").is_file()


@pytest.mark.slow
def test_a_rerun_after_a_kill_before_the_first_checkpoint_counts_no_step_twice(compose, tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from gait_sweep.run.train import train

    cfg = compose(["train=smoke", "train.max_iterations=3", "train.save_interval=10", "train.log_envs=0"])
    train(cfg, tmp_path)  # saves only its last checkpoint: stands for a run killed before its first
    for p in tmp_path.glob("model_*.pt"):
        p.unlink()
    train(cfg, tmp_path)
    ea = EventAccumulator(str(tmp_path), size_guidance={"scalars": 0})
    ea.Reload()
    steps = [e.step for e in ea.Scalars("Loss/value")]
    assert steps == [0, 1, 2]


def test_a_failure_on_a_full_disk_is_returned_in_one_line_and_leaves_no_half_file(tmp_path, monkeypatch):
    from gait_sweep.run import job

    real_write = Path.write_text

    def disk_full(self, data, *args, **kwargs):
        real_write(self, data[:10], *args, **kwargs)
        raise OSError(28, "No space left on device", str(self))

    try:
        open(tmp_path / "missing" / "events.out", "rb")
    except FileNotFoundError:
        monkeypatch.setattr(Path, "write_text", disk_full)
        trace = job.mark_failed(tmp_path)
        cause = job.failure_cause()
    monkeypatch.undo()
    assert "FileNotFoundError" in trace and "not recorded in" in trace and "No space left on device" in trace
    assert not list(tmp_path.glob("failed.txt*"))
    assert cause == f"No such file or directory: {tmp_path / 'missing' / 'events.out'}"
    assert trace.splitlines()[-2] == f"error: {cause}"  # the traceback, then its cause's one line
    try:
        open(tmp_path / "missing" / "events.out", "rb")
    except FileNotFoundError:
        assert job.mark_failed(tmp_path) is None
    assert (tmp_path / "failed.txt").read_text().splitlines()[-1] == f"error: {cause}"


def test_a_slurm_job_uses_no_more_cpus_than_it_was_given(monkeypatch):
    """A cluster that does not bind tasks to CPUs leaves the whole node in the affinity mask."""
    import os

    from gait_sweep.run import resources

    mask = len(os.sched_getaffinity(0))
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "1")
    assert resources.available_cpus() == 1
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", str(mask + 8))  # more than the mask: the mask wins
    assert resources.available_cpus() == mask
    monkeypatch.setenv("SLURM_CPUS_PER_TASK", "")
    assert resources.available_cpus() == mask


def test_automatic_thread_counts_are_the_jobs_share_and_explicit_ones_stay(compose, monkeypatch):
    from gait_sweep.run import resources

    monkeypatch.setattr(resources, "available_cpus", lambda: 8)
    assert resources.cpu_share(1) == 8 and resources.cpu_share(2) == 4 and resources.cpu_share(16) == 1
    auto = resources.with_threads(compose([]), parallel_jobs=2)
    assert auto.torch_threads == 4 and auto.env.nthread == 4
    fixed = resources.with_threads(compose(["torch_threads=1", "env.nthread=3"]), parallel_jobs=2)
    assert fixed.torch_threads == 1 and fixed.env.nthread == 3
    with pytest.raises(ConfigError, match="torch_threads: must be >= 0"):
        compose(["torch_threads=-1"])


def test_a_bfloat16_update_on_a_cpu_without_bfloat16_instructions_is_warned_of(compose, tmp_path):
    from gait_sweep.run import resources

    x86 = tmp_path / "x86"
    x86.write_text("processor\t: 0\nmodel name\t: AMD EPYC\nflags\t\t: fpu sse2 avx2 avx512f\n\nprocessor\t: 1\n")
    amx = tmp_path / "amx"
    amx.write_text("processor\t: 0\nflags\t\t: fpu avx512f avx512_bf16 amx_bf16 amx_tile\n")
    arm = tmp_path / "arm"
    arm.write_text("processor\t: 0\nFeatures\t: fp asimd bf16 i8mm\n")
    assert resources.cpu_flags(x86) == {"fpu", "sse2", "avx2", "avx512f"}
    assert resources.cpu_flags(tmp_path / "none") is None
    bf16 = compose(["ppo.mixed_precision=true"])
    assert "ppo.mixed_precision=true on a CPU without" in resources.bf16_warning(bf16, resources.cpu_flags(x86))
    assert resources.bf16_warning(bf16, resources.cpu_flags(amx)) is None
    assert resources.bf16_warning(bf16, resources.cpu_flags(arm)) is None
    assert resources.bf16_warning(bf16, None) is None  # the flags unknown: nothing claimed
    assert resources.bf16_warning(compose([]), resources.cpu_flags(x86)) is None  # fp32


def test_a_bad_value_from_the_command_line_names_the_override_not_the_group_file(compose):
    with pytest.raises(ConfigError) as err:
        compose(["control=torque", "control.prior.kp=-1.0"])
    assert str(err.value).startswith("command-line override control.prior.kp=-1.0: control.prior.kp: must be >= 0")
    with pytest.raises(ConfigError) as err:
        compose(["control=pd", "control.prior.kp=80.0"])  # the check is on control.prior, in the file chosen
    assert "control/pd.yaml: control.prior: a PD prior is for torque" in str(err.value)


@pytest.mark.slow
def test_a_bad_job_anywhere_in_a_sweep_stops_it_before_any_job_starts(tmp_path):
    root = tmp_path / "sweep"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", "seed=0,-1", "train=smoke",
                        f"hydra.sweep.dir={root}"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "config error in sweep job seed=-1" in r.stderr and "seed: must be in" in r.stderr
    assert not root.exists() or not [p for p in root.iterdir() if p.is_dir()]  # seed=0 never started


def test_sweep_overrides_expand_like_hydra():
    from gait_sweep.run.sweepcheck import sweep_overrides

    jobs = sweep_overrides(["+experiment=laptop", "gait=pace,trot", "seed=1"], {"constraints": "soft,hard", "seed": "0,1"})
    assert sorted(map(sorted, jobs)) == sorted(sorted(["+experiment=laptop", f"constraints={c}", f"gait={g}", "seed=1"])
                                               for c in ("soft", "hard") for g in ("pace", "trot"))


@pytest.fixture
def small_fs(tmp_path):
    """A real file system of 200 KiB (tmpfs; mounting needs root, as on this project's machines):
    the mount point and a function that remounts it read-only."""
    mnt = tmp_path / "fs"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", str(mnt)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")

    def read_only():
        subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True)

    yield mnt, read_only
    subprocess.run(["umount", str(mnt)], check=True)


@pytest.mark.slow
def test_a_full_disk_fails_the_run_in_one_line_naming_the_file_and_leaves_no_half_checkpoint(tmp_path, small_fs):
    mnt, _ = small_fs
    out = mnt / "run"
    r = _run(tmp_path, out, "train=smoke")
    assert r.returncode == 1
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith(f"error: No space left on device: {out}/") and last.endswith(f"(job {out})"), last
    assert (out / "run.json").is_file()  # it got past the claim and failed while training
    assert not list(out.glob("*.pt.part")) and not list(out.glob("failed.txt*")) and not (out / "__main__.log").exists()


@pytest.mark.slow
def test_a_read_only_run_directory_is_refused_in_one_line(tmp_path, small_fs):
    mnt, read_only = small_fs
    out = mnt / "run"
    out.mkdir()
    read_only()
    r = _run(tmp_path, out, "train=smoke")
    assert r.returncode == 1
    assert r.stderr.strip() == f"error: {out}: Read-only file system: {out}/lock", r.stderr[-2000:]


@pytest.mark.slow
def test_run_records_are_read_before_they_are_trusted(tmp_path):
    """A malformed run.json is refused naming it; a truncated done.json, or a done.json whose eval.json
    is gone, no longer skips the job: it runs again (training already complete) and evaluates."""
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "gait_sweep", "train=smoke", "eval.duration_s=0.3", f"hydra.run.dir={out}"]
    run = lambda: subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)  # noqa: E731
    assert run().returncode == 0 and (out / "eval.json").is_file()

    done = out / "done.json"
    done.write_text(done.read_text()[:20])  # truncated
    r = run()
    assert r.returncode == 0, r.stderr[-2000:]
    assert "is not a valid record: the job runs again" in r.stdout and "training already complete" in r.stdout
    assert json.loads(done.read_text())["config_hash"]

    (out / "eval.json").unlink()
    r = run()
    assert r.returncode == 0 and "done.json, but no eval.json: the job runs again" in r.stdout
    assert (out / "eval.json").is_file()
    assert "already complete (done.json, same config): skipped" in run().stdout  # whole again: skipped

    (out / "run.json").write_text('{"config_hash": ')
    r = run()
    assert r.returncode == 2 and f"{out / 'run.json'}: not a valid run record" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.slow
def test_a_selection_that_is_not_the_runs_is_refused_by_field(tmp_path):
    """selection.json records the run's config hash; one made for another config, or naming a
    checkpoint the directory lacks, is refused with the file and field named, before anything runs."""
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train=smoke", "eval.duration_s=0.3", "eval.select.duration_s=0.2",
                        f"hydra.run.dir={out}"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    selection = out / "selection.json"
    record = json.loads(selection.read_text())
    assert record["config_hash"] == json.loads((out / "run.json").read_text())["config_hash"]
    evaluate = [sys.executable, "-m", "gait_sweep.run.evaluate", str(out), "--duration", "0.2", "--no-mcap"]
    for field, value, says in (("chosen", "model_99.pt", "chosen: 'model_99.pt' is not a checkpoint of this run"),
                               ("chosen", "../model_0.pt", "chosen: '../model_0.pt' is not a checkpoint"),
                               ("config_hash", "0123456789abcdef", "config_hash: made for config 0123456789abcdef")):
        selection.write_text(json.dumps({**record, field: value}))
        r = subprocess.run(evaluate, cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and f"{selection}: {says}" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (out / "eval_0.2s.json").exists()
    selection.write_text(json.dumps({k: v for k, v in record.items() if k != "config_hash"}))  # an older file
    r = subprocess.run(evaluate, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and (out / "eval_0.2s.json").is_file(), r.stderr[-2000:]


def test_a_gait_name_that_is_no_file_name_is_refused(compose):
    with pytest.raises(ConfigError) as err:
        compose(["gait=trot", "gait.name=a/b"])
    assert "gait.name: letters, digits, '_' and '-' only, got 'a/b'" in str(err.value)


@pytest.mark.slow
def test_re_evaluation_and_re_scoring_take_the_run_directory_lock(tmp_path):
    """A second process in a run directory (its job, or another evaluation) is refused by name, and
    writes nothing; with the lock free the same command runs."""
    out = tmp_path / "run"
    assert _run(tmp_path, out, "train=smoke").returncode == 0
    with RunLock(out):
        for cmd in (["gait_sweep.run.evaluate", str(out), "--duration", "0.2"], ["gait_sweep.run.selection", str(out)]):
            r = subprocess.run([sys.executable, "-m", *cmd], cwd=tmp_path, capture_output=True, text=True, timeout=120)
            assert r.returncode == 2 and "in use by pid" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not list(out.glob("eval*.json")) and not list(out.glob("*.part"))
    r = subprocess.run([sys.executable, "-m", "gait_sweep.run.evaluate", str(out), "--duration", "0.2", "--no-mcap"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and (out / "eval_0.2s.json").is_file(), r.stderr[-2000:]


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
@pytest.mark.parametrize("sig, code, name", [(signal.SIGTERM, 143, "SIGTERM"), (signal.SIGINT, 130, "Ctrl-C")])
def test_a_signal_ends_a_job_in_one_line_and_the_same_command_resumes(tmp_path, sig, code, name):
    """The signal stops training at the end of its iteration with a checkpoint there, far from the
    save interval's next one, and the same command resumes from it."""
    root = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "gait_sweep", "-m", "seed=0", "train=smoke", "train.max_iterations=400",
           "train.save_interval=1000", "evaluate_after_training=false", f"hydra.sweep.dir={root}"]
    # a suite started in the background (`nohup ... &`) passes SIGINT on ignored, and Python then turns
    # Ctrl-C into nothing: the job gets the default disposition back, as a terminal's foreground job has
    p = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_default_sigint)
    job = root / "seed=0,train.max_iterations=400,train.save_interval=1000,train=smoke"
    deadline = time.time() + 120
    while not list(job.glob("model_0.pt")) and time.time() < deadline and p.poll() is None:
        time.sleep(0.2)
    time.sleep(2.0)  # some iterations past the only checkpoint the save interval makes
    assert p.poll() is None, "the job ended before it was signalled"
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    assert p.returncode == code, f"stderr: {err[-1500:]}\nstdout: {out[-1500:]}"
    saved = sorted(int(c.stem.split("_")[1]) for c in job.glob("model_*.pt"))
    assert saved[0] == 0 and len(saved) == 2 and 0 < saved[1] < 399, saved
    assert "stopping at the end of this iteration, with a checkpoint" in err
    assert f"interrupted ({name})" in err and f"last checkpoint model_{saved[1]}.pt of 400" in err
    assert "the same command resumes" in err and "Traceback" not in err
    ends = [json.loads(line) for line in (root / "progress.jsonl").read_text().splitlines()]
    assert ends[-1]["status"] == "interrupted"
    with RunLock(job):  # the lock went with the process
        pass
    again = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    first = ""
    while "resuming from" not in first and again.poll() is None:
        first += again.stdout.readline()
    again.send_signal(signal.SIGTERM)
    again.communicate(timeout=60)
    assert f"resuming from model_{saved[1]}.pt: iterations {saved[1] + 1}..399" in first


def test_a_second_signal_stops_training_at_once_and_a_late_one_when_the_loop_ends(monkeypatch):
    import os

    from gait_sweep.run.stopping import StopAtIteration

    monkeypatch.setattr(signal, "getsignal", signal.getsignal)  # restored handlers are the test's own
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        saved = []
        with pytest.raises(KeyboardInterrupt), StopAtIteration() as stop:
            stop.check(lambda: saved.append("early"))  # no signal yet: nothing saved, training goes on
            os.kill(os.getpid(), signal.SIGINT)
            assert stop.signum == signal.SIGINT and not saved  # remembered, not raised
            with pytest.raises(KeyboardInterrupt):  # the second one is not deferred
                os.kill(os.getpid(), signal.SIGINT)
            stop.check(lambda: saved.append("checkpoint"))
        assert saved == ["checkpoint"]
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handed back
        with pytest.raises(KeyboardInterrupt), StopAtIteration():
            os.kill(os.getpid(), signal.SIGINT)  # after the loop's last check: raised on leaving
    finally:
        signal.signal(signal.SIGINT, previous)


@pytest.mark.slow
def test_tb_summary_names_a_missing_argument_or_directory(tmp_path):
    r = subprocess.run([sys.executable, "-m", "gait_sweep.run.tb_summary"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "the following arguments are required: root" in r.stderr
    r = subprocess.run([sys.executable, "-m", "gait_sweep.run.tb_summary", str(tmp_path / "nowhere")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "not a gait_sweep run or sweep directory" in r.stderr


@pytest.mark.slow
def test_a_run_directory_that_is_a_file_is_refused_in_one_line(tmp_path):
    f = tmp_path / "notes.txt"
    f.write_text("mine")
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train=smoke", f"hydra.run.dir={f}"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "a file, not a directory" in r.stderr and "Traceback" not in r.stderr
    assert f.read_text() == "mine"


def test_a_run_directory_that_cannot_be_made_is_named_with_why(tmp_path, capsys):
    import os

    from gait_sweep.__main__ import _not_a_directory, _refuse_file_as_directory

    (tmp_path / "f").write_text("mine")
    os.symlink(tmp_path / "nowhere", tmp_path / "dangling")
    os.symlink(tmp_path / "loop_b", tmp_path / "loop_a")
    os.symlink(tmp_path / "loop_a", tmp_path / "loop_b")
    assert _not_a_directory(tmp_path / "f" / "sub") == f"{tmp_path / 'f'} is a file, not a directory"
    assert _not_a_directory(tmp_path / "dangling" / "run") == (
        f"{tmp_path / 'dangling'} is a symlink to {tmp_path / 'nowhere'}, which does not exist")
    assert _not_a_directory(tmp_path / "loop_a" / "run") == f"{tmp_path / 'loop_a'} is a symlink loop"
    assert _not_a_directory(tmp_path / "new" / "run") is None
    with pytest.raises(SystemExit) as ex:
        _refuse_file_as_directory([f"hydra.sweep.dir={tmp_path / 'f' / 'sub'}"])
    assert ex.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1 and (tmp_path / "f").read_text() == "mine"


def test_a_python_tag_in_a_config_dir_is_one_line_naming_file_and_line(tmp_path, capsys):
    from gait_sweep.__main__ import _refuse_unreadable_yaml

    (tmp_path / "gait").mkdir()
    bad = tmp_path / "gait" / "x.yaml"
    bad.write_text("name: x\nsequence: !!python/object/apply:os.system ['touch pwned']\n")
    with pytest.raises(SystemExit) as ex:
        _refuse_unreadable_yaml(["--config-dir", str(tmp_path), "gait=x"])
    err = capsys.readouterr().err
    assert ex.value.code == 2 and err.startswith(f"error: {bad}, line 2: could not determine a constructor")
    assert err.count("\n") == 1 and not (tmp_path / "pwned").exists()
    _refuse_unreadable_yaml(["gait=x"])  # no config dir: nothing to read, no exit
