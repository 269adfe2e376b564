from __future__ import annotations

import numpy as np
import pytest

from gait_sweep.config import ABORT_NAMES, ConfigError, ConstraintsConfig
from gait_sweep.mdp import constraints as C

CFG = ConstraintsConfig()


def state(**over) -> C.AbortState:
    n = 3
    base = dict(non_foot_contact=np.zeros(n, dtype=bool), base_height=np.full(n, 0.56), base_height_init=0.56,
                base_xy=np.zeros((n, 2)), yaw=np.zeros(n))
    base.update(over)
    return C.AbortState(**base)


def test_wrong_contact():
    assert C.wrong_contact(state(non_foot_contact=np.array([False, True, False]))).tolist() == [False, True, False]


def test_exceeding_height_bounds_are_open():
    h = np.array([0.56 - 0.2, 0.56 - 0.19, 0.56 + 0.099, 0.56 + 0.1, 0.2])
    hit = C.exceeding_height(state(base_height=h, non_foot_contact=np.zeros(5, bool)), CFG.height_below,
                             CFG.height_above)
    assert hit.tolist() == [True, False, False, True, True]


def test_exceeding_yaw_60_and_40():
    yaw = np.deg2rad([-65.0, 50.0, 30.0])
    assert C.exceeding_yaw_60(state(yaw=yaw)).tolist() == [True, False, False]
    assert C.exceeding_yaw_40(state(yaw=yaw)).tolist() == [True, True, False]


def test_exceeding_xy_corridor():
    xy = np.array([[-0.31, 0.0], [2.0, 0.11], [5.0, -0.09]])
    assert C.exceeding_xy(state(base_xy=xy), CFG.corridor_x_min, CFG.corridor_y_max).tolist() == [True, True, False]


def test_abort_sets_follow_the_footnotes(compose):
    cfg = compose([])
    assert cfg.constraints.aborts == ["wrong_contact", "height", "yaw_60"]  # footnote 1
    assert compose(["constraints=hard"]).constraints.aborts == ["wrong_contact", "height", "yaw_40", "corridor"]
    assert cfg.eval.aborts.aborts == ["wrong_contact", "height", "yaw_60"]  # footnote 3
    assert set(C.ABORTS) == set(ABORT_NAMES)


def test_evaluate_aborts_returns_each_configured_abort():
    out = C.evaluate_aborts(ConstraintsConfig(aborts=["height", "corridor"]), state())
    assert list(out) == ["height", "corridor"] and not any(v.any() for v in out.values())


def test_unknown_abort_name_is_refused():
    with pytest.raises(ConfigError, match=r"constraints\.aborts\[1\]: unknown abort 'yaw'"):
        ConstraintsConfig(aborts=["height", "yaw"])


def test_the_constraint_schema_is_built_from_the_abort_declarations():
    """Each declared threshold is a field of the constraint set with its declared default, and the
    configured value reaches the abort: a corridor narrowed to 0.05 m ends an episode 0.08 m off the line."""
    fields = {f.name: f.default for f in __import__("dataclasses").fields(ConstraintsConfig)}
    for abort in C.ABORTS.values():
        for t in abort.thresholds:
            assert fields[t.name] == t.default
    assert ABORT_NAMES == tuple(C.ABORTS) and [a.equation for a in C.ABORTS.values()] == [16, 17, 18, 19, 20]
    xy = np.array([[0.0, 0.08], [0.0, 0.0], [0.0, -0.08]])
    narrow = ConstraintsConfig(aborts=["corridor"], corridor_y_max=0.05)
    assert C.evaluate_aborts(narrow, state(base_xy=xy))["corridor"].tolist() == [True, False, True]
    assert not C.evaluate_aborts(ConstraintsConfig(aborts=["corridor"]), state(base_xy=xy))["corridor"].any()
