"""The throughput benchmark runs end to end on a tiny budget and prints its ratios."""

from gait_sweep import bench


def test_bench_prints_every_ratio(capsys):
    bench.main(["--num-envs", "8", "--threads", "1", "--steps", "2", "--rounds", "2", "--iterations", "1",
                "--log-envs", "1", "--side-by-side", "2", "train=smoke", "train.num_steps_per_env=4"])
    out = capsys.readouterr().out
    assert "env / raw ratio" in out
    assert "training + MCAP log" in out
    assert "2 jobs side by side, 1 thread(s) each" in out
    assert "speed-up of the CPU share" in out
