from __future__ import annotations

import numpy as np
import pytest

from gait_sweep.evaluate import contact_diagram, footfall_order
from gait_sweep.select import checkpoint_score


def result(*cmds):
    return {"commands": [dict(command=[v, 0, 0], mean_forward_speed=speed, survived_fraction=alive, **extra)
                         for v, speed, alive, extra in cmds]}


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
    assert contact_diagram(history) == ["LF ###..#", "RF ..###.", "LH ..###.", "RH ###..#"]
