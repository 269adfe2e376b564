"""Scale-out through Hydra launcher plugins: a tiny 2-job sweep through joblib and through
submitit_local (the code path of SLURM), and the cluster presets compose."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize("launcher, extra", [("parallel", ["env.nthread=1", "torch_threads=1"]), ("processes", [])])
def test_two_job_sweep_through_a_launcher(tmp_path, launcher, extra):
    root = tmp_path / "sweep"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "-m", f"hydra/launcher={launcher}", "gait=trot,pace",
                        "train=smoke", "eval.duration_s=0.3", "eval.select.duration_s=0.2", *extra,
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


@pytest.mark.parametrize("launcher, target", [
    ("slurm", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"),
    ("processes", "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher"),
    ("parallel", "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"),
])
def test_launcher_presets_compose(tmp_path, launcher, target):
    r = subprocess.run([sys.executable, "-m", "gait_sweep", f"hydra/launcher={launcher}",
                        "hydra.launcher.partition=gpu" if launcher == "slurm" else "seed=0",
                        "--cfg", "hydra", "-p", "hydra.launcher"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"_target_: {target}" in r.stdout
    if launcher == "slurm":
        assert "partition: gpu" in r.stdout and "gpus_per_node: 1" in r.stdout
