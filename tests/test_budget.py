"""The budget study (`gait-sweep budget`): which checkpoints it evaluates, the change per doubling on
hand-made rows, and a real run's checkpoints exported and evaluated with its table and figure."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from gait_sweep.config import ConfigError
from studies.budget import main, planned, with_changes


def _saved(run, iterations):
    run.mkdir()
    for n in iterations:
        (run / f"model_{n}.pt").write_bytes(b"")
    return run


def test_the_default_checkpoints_are_the_grid_budget_and_its_doublings_then_the_last(tmp_path):
    run = _saved(tmp_path / "run", [0, 50, 650, 1300, 1950, 2600, 3000])
    assert [p.name for p in planned(run, None)] == ["model_650.pt", "model_1300.pt", "model_2600.pt", "model_3000.pt"]
    assert [p.name for p in planned(run, [50, 1950])] == ["model_50.pt", "model_1950.pt"]
    resumed = _saved(tmp_path / "resumed", [1500, 2550, 2600, 2650])  # a kit's checkpoint, then its own
    assert [p.name for p in planned(resumed, None)] == ["model_2600.pt", "model_2650.pt"]
    with pytest.raises(ConfigError, match=r"--at 700: .* has no model_700.pt \(its checkpoints: model_0.pt .. model_3000.pt\)"):
        planned(run, [700])
    with pytest.raises(ConfigError, match="no checkpoints"):
        planned(_saved(tmp_path / "empty", []), None)


def test_changes_are_against_the_previous_checkpoint_at_the_same_speed():
    df = pd.DataFrame([
        {"run": "a", "iteration": 650, "vx": 1.0, "cot": 1.0, "match": 0.5},
        {"run": "a", "iteration": 1300, "vx": 1.0, "cot": 0.8, "match": 0.7},
        {"run": "a", "iteration": 650, "vx": 2.0, "cot": 2.0, "match": 0.4},
        {"run": "a", "iteration": 1300, "vx": 2.0, "cot": 2.1, "match": 0.3},
    ])
    out = with_changes(df).set_index(["iteration", "vx"])
    assert out.loc[(1300, 1.0), "cot_change_pct"] == pytest.approx(-20.0)
    assert out.loc[(1300, 2.0), "cot_change_pct"] == pytest.approx(5.0)
    assert out.loc[(1300, 1.0), "match_change"] == pytest.approx(0.2)
    assert pd.isna(out.loc[(650, 1.0), "cot_change_pct"])


@pytest.mark.slow
def test_a_runs_checkpoints_are_exported_evaluated_and_tabulated(tmp_path, capsys):
    from omegaconf import OmegaConf

    from gait_sweep.config import compose_config, config_json
    from gait_sweep.run.train import train

    cfg = compose_config(["train=smoke", "gait=trot", "train.max_iterations=3"])
    run = tmp_path / "run"
    train(cfg, run)
    (run / ".hydra").mkdir()
    (run / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(config_json(cfg))))
    out = tmp_path / "budget"
    assert main([str(run), "--out", str(out), "--at", "0,2"]) == 0
    for n in (0, 2):
        assert {p.name for p in (out / "trot_s0" / f"model_{n}").iterdir()} >= {"policy.onnx", "policy.json", "eval.json"}
        assert json.loads((out / "trot_s0" / f"model_{n}" / "eval.json").read_text())["checkpoint"] == "policy.onnx"
    df = pd.read_csv(out / "budget.csv")
    assert sorted(df["iteration"].unique()) == [0, 2] and set(df["vx"]) == {1.0, 2.0, 3.0}
    assert df.loc[df["iteration"] == 2, "samples_m"].iloc[0] == pytest.approx(3 * 16 * 8 / 1e6)
    assert "| trot_s0 | 2 |" in (out / "budget.md").read_text()
    assert (out / "budget.png").stat().st_size > 0
    # a rerun evaluates nothing again: the cached eval.json files are read back
    before = (out / "trot_s0" / "model_2" / "eval.json").stat().st_mtime_ns
    assert main([str(run), "--out", str(out), "--at", "0,2"]) == 0
    assert (out / "trot_s0" / "model_2" / "eval.json").stat().st_mtime_ns == before
    # a checkpoint evaluated before stays in the table when the plan moves on and the run loses it
    (run / "model_0.pt").unlink()
    assert main([str(run), "--out", str(out), "--at", "2"]) == 0
    assert sorted(pd.read_csv(out / "budget.csv")["iteration"].unique()) == [0, 2]
    capsys.readouterr()
    assert main([str(run), "--out", str(out), "--at", "7"]) == 2  # a checkpoint the run never saved
    assert "error: --at 7: " in (err := capsys.readouterr().err) and "has no model_7.pt" in err
    assert main([str(run), "--out", str(out), "--at", "two"]) == 2
    assert "error: --at two: comma-separated iterations" in capsys.readouterr().err
