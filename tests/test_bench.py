"""The throughput benchmark runs end to end on a tiny budget and prints its ratios."""

import pytest

from gait_sweep.tools import bench


@pytest.mark.slow
def test_bench_prints_every_ratio(capsys):
    bench.main(["--num-envs", "8", "--threads", "1", "--steps", "2", "--rounds", "2", "--iterations", "1",
                "--log-envs", "1", "--side-by-side", "2", "train=smoke", "train.num_steps_per_env=4"])
    out = capsys.readouterr().out
    assert "env / raw ratio" in out
    assert "training + MCAP log" in out
    assert "2 jobs side by side, 1 thread(s) each" in out
    assert "speed-up of the CPU share" in out


def test_bench_training_ratio_replays_the_trainings_own_steps():
    """The training figure's raw baseline replays exactly the physics the measured iterations did: one
    (start state, control) pair per env step, and a finite positive rate for both."""
    from gait_sweep.config import compose_config

    cfg = compose_config(["train=smoke", "train.num_envs=8", "train.num_steps_per_env=4", "env.nthread=1",
                          "torch_threads=1"])
    out = bench.bench_train(cfg, iterations=2, replay=True)
    assert out["steps_per_s"] > 0 and out["raw_steps_per_s"] > 0
    assert out["collect_s"] > 0 and out["learn_s"] > 0


@pytest.mark.slow
def test_bench_prints_training_over_raw_profile_and_learn_variants(capsys):
    bench.main(["--num-envs", "8", "--threads", "1", "--rounds", "0", "--iterations", "1", "--log-envs", "0",
                "--profile", "train=smoke", "train.num_steps_per_env=4"])
    out = capsys.readouterr().out
    assert "training / raw" in out and "collect alone / raw" in out
    assert "collect physics (mujoco.rollout)" in out and "learn   matrix products" in out
    assert "returns and advantages (GAE)" in out


@pytest.mark.slow
def test_profile_parts_add_up_to_the_iteration():
    """Every timed part of collect lies inside collect: the uncovered rest is not negative, and the
    learn classes (scaled profiler self times) add up to the update's measured time."""
    from gait_sweep.config import compose_config
    from gait_sweep.tools.profiling import profile_iteration

    cfg = compose_config(["train=smoke", "train.num_envs=8", "train.num_steps_per_env=4", "env.nthread=1",
                          "torch_threads=1"])
    p = profile_iteration(cfg, iterations=2)
    assert p["collect"]["physics (mujoco.rollout)"] > 0
    assert all(v >= 0 for k, v in p["collect"].items() if k != "runner loop, the rest")
    assert p["collect"]["runner loop, the rest"] > -0.05 * p["collect_s"]  # timer overhead at most
    assert abs(sum(p["collect"].values()) - p["collect_s"]) < 1e-9
    assert abs(sum(p["learn"].values()) - p["learn_s"]) < 1e-9


def test_onnx_spinning_benchmark_runs_a_distillation_both_ways(capsys):
    """The committed teachers' sessions reopened spinning (onnxruntime's default) and asleep (ours), and
    a distillation's iterations measured under each."""
    from pathlib import Path

    policies = Path(__file__).resolve().parents[1] / "docs" / "results" / "convergence" / "policies"
    teachers = ",".join(f"'{policies / name}'" for name in ("trot_100hz_s1", "pace_100hz_s1"))
    bench.main(["--num-envs", "8", "--threads", "1", "--iterations", "1", "--onnx-spinning", "train=smoke",
                "train.num_steps_per_env=4", "control=torque", "gait=all", "gait.gaits=[trot,pace]",
                "control.prior.kp=0", "control.prior.kd=0", "train.algorithm=distill", "gait.mode=free",
                f"train.distill.teachers=[{teachers}]"])
    out = capsys.readouterr().out
    assert "distillation, 2 teachers on 1 thread(s)" in out and "speed-up: " in out


def test_onnx_sessions_sleep_when_idle_unless_asked_to_spin():
    from pathlib import Path

    from gait_sweep.run.resources import onnx_session

    onnx = Path(__file__).resolve().parents[1] / "docs" / "results" / "convergence" / "policies" / "trot_100hz_s1" / "policy.onnx"
    for spinning, flag in ((False, "0"), (True, "1")):
        options = onnx_session(onnx, 2, spinning).get_session_options()
        assert options.get_session_config_entry("session.intra_op.allow_spinning") == flag
        assert options.intra_op_num_threads == 2
