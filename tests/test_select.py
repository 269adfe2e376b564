from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from gait_sweep.run.evaluation import contact_diagram, footfall_order
from gait_sweep.run.selection import checkpoint_score


def result(*cmds):
    """The fields of an EvalResult that the score reads (the rest do not enter it)."""
    return SimpleNamespace(commands=[
        SimpleNamespace(vx=v, mean_forward_speed=speed, survived_fraction=alive, gait_match=extra.get("gait_match"))
        for v, speed, alive, extra in cmds])


def test_score_is_one_for_a_perfect_run_and_falls_with_each_shortfall():
    assert checkpoint_score(result((1.0, 1.0, 1.0, {}), (2.0, 2.0, 1.0, {})), gait_weight=True) == 1.0
    # 10% slow at 1 m/s, fell half way at 2 m/s
    assert checkpoint_score(result((1.0, 0.9, 1.0, {}), (2.0, 2.0, 0.5, {})), True) == pytest.approx((0.9 + 0.5) / 2)
    # running backwards at twice the speed scores 0, not negative
    assert checkpoint_score(result((1.0, -1.0, 1.0, {}),), True) == 0.0


def test_score_weights_gait_match_only_when_asked():
    r = result((1.0, 1.0, 1.0, {"gait_match": 0.7}))
    assert checkpoint_score(r, gait_weight=True) == pytest.approx(0.7)
    assert checkpoint_score(r, gait_weight=False) == 1.0


def test_footfall_order_and_diagram():
    lf_rh, rf_lh = [True, False, False, True], [False, True, True, False]
    history = np.array([lf_rh, lf_rh, [True] * 4, rf_lh, rf_lh, lf_rh])
    assert footfall_order(history) == ["LF+RH", "LF+RF+LH+RH", "RF+LH", "LF+RH"]
    assert contact_diagram(history) == ["LH ..###.", "RH ###..#", "LF ###..#", "RF ..###."]  # the paper's rows


@pytest.mark.slow
def test_selection_check_rescores_every_checkpoint_at_full_length(tmp_path):
    import subprocess
    import sys

    from studies.selection_check import compare

    run = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train=smoke", "gait=trot", "eval.duration_s=0.4",
                        "eval.select.duration_s=0.2", "eval.mcap=false", "train.log_envs=0",
                        f"hydra.run.dir={run}"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    before = sorted(p.name for p in run.iterdir())
    c = compare(run)
    assert c.select_duration_s == 0.2 and c.full_duration_s == 0.4
    assert c.last.checkpoint == "model_1.pt"
    # each pick's score is that checkpoint's own at full length, scored here independently
    from gait_sweep.run.evaluation import evaluate_checkpoint
    from gait_sweep.run.rundir import load_run_config
    from gait_sweep.run.selection import checkpoint_score

    cfg = load_run_config(run)
    full = {ck: checkpoint_score(evaluate_checkpoint(cfg, run / ck, 0.4), cfg.eval.select.gait_weight)
            for ck in ("model_0.pt", "model_1.pt")}
    for pick in (c.short, c.full, c.last):
        assert pick.full_score == pytest.approx(full[pick.checkpoint], abs=1e-12)
    assert c.full.checkpoint == max(reversed(list(full)), key=full.get)
    assert 0.0 <= c.short.full_score <= 1.0 and c.short.commands == 3
    assert sorted(p.name for p in run.iterdir()) == before  # nothing written into the run
