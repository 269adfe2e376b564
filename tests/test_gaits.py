from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from gait_sweep.config import CONF_DIR, ConfigError, GaitConfig, discover_gaits, load_gait
from gait_sweep.mdp.rewards import gait_generation
from gait_sweep.sim.gaits import GaitTracker, contact_masks

SETS = ("all",)  # gait files that name other gaits (one policy for several)
GAITS = sorted(p.stem for p in (CONF_DIR / "gait").glob("*.yaml") if p.stem not in SETS)
DT = 0.02


def gait_slot(env) -> slice:
    """The gait-reference columns of env's observation (gait_sweep.sim.observations' table)."""
    from gait_sweep.sim.observations import layout

    return layout(env.cfg)["gait_reference"]


def mask(*legs: str) -> list[bool]:
    return [leg in legs for leg in ("LF", "RF", "LH", "RH")]


@pytest.mark.parametrize("name", GAITS + list(SETS))
def test_every_gait_file_loads(name):
    gait = load_gait(CONF_DIR / "gait" / f"{name}.yaml")
    assert gait.name == name
    assert gait.is_set == (name in SETS)
    assert (len(gait.sequence) == 0) == (name == "none" or gait.is_set)


def test_gaits_are_discovered_from_the_gait_group_in_table_order(tmp_path):
    from analysis.load.paper import GAITS as TABLE_ROWS

    names = [g.name for g in discover_gaits()]
    assert sorted(names) == GAITS and names[-1] == "none" and [g for g, _ in TABLE_ROWS] == names
    assert dict(TABLE_ROWS)["half_bound"] == "Half bound" and dict(TABLE_ROWS)["none"] == "Without gait reference"
    # a new gait is one YAML file
    (tmp_path / "gait").mkdir()
    for p in (CONF_DIR / "gait").glob("*.yaml"):
        (tmp_path / "gait" / p.name).write_text(p.read_text())
    (tmp_path / "gait" / "bound.yaml").write_text("name: bound\nsequence: [[LF, RF], [LH, RH]]\n")
    found = [(g.name, g.display_name) for g in discover_gaits(tmp_path)]
    assert ("bound", "Bound") in found and found[-1][0] == "none"


def test_footfall_orders_follow_gaits_md():
    seq = {n: contact_masks(load_gait(CONF_DIR / "gait" / f"{n}.yaml").sequence) for n in GAITS}
    assert seq["trot"].tolist() == [mask("LF", "RH"), mask("RF", "LH")]
    assert seq["pace"].tolist() == [mask("LF", "LH"), mask("RF", "RH")]
    assert seq["canter"].tolist() == [mask("RH"), mask("LH", "RF"), mask("LF")]
    assert seq["half_bound"].tolist() == [mask("LH", "RH"), mask("RF"), mask("LF")]
    assert seq["rotary_gallop"].tolist() == [mask("RH"), mask("LH"), mask("LF"), mask("RF")]


@pytest.mark.parametrize("body,message", [
    ("sequence: [[LF, RH], [RF, XX]]", r"gait\.sequence\[1\]: unknown leg 'XX'"),
    ("sequence: []", r"gait\.sequence: empty"),
    ("sequence: [[LF, RH]]", r"gait\.sequence: a single contact set"),
    ("sequence: [[LF, RH], [RH, LF], [RF, LH]]", r"gait\.sequence\[0\] and \[1\]: the same contact set"),
    ("sequence: [[LF, RH], [RF, LH], [RH, LF]]", r"gait\.sequence\[2\] and \[0\] \(the cycle wraps around\)"),
    ("sequence: [LF, RH]", r"gait\.sequence\[0\]: expected a list of leg names"),
    ("sequence: [[LF, RH], [1, 2]]", r"gait\.sequence\[1\]: expected a list of leg names"),
    ("sequence: [[LF, LF], [RF]]", r"gait\.sequence\[0\]: a leg is listed twice"),
    ("sequence: [[LF], [RF]]\nmode: clock", r"gait\.mode"),
    ("sequence: [[LF], [RF]]\nperiod_s: fast", r"gait\.period_s"),
])
def test_malformed_gait_is_refused_naming_file_and_entry(tmp_path, body, message):
    path = tmp_path / "bad.yaml"
    path.write_text("name: bad\n" + body + "\n")
    with pytest.raises(ConfigError, match=message) as err:
        load_gait(path)
    assert str(path) in str(err.value)


@pytest.mark.slow
def test_cli_refuses_a_users_malformed_gait_before_training(tmp_path):
    """One YAML file on an extra config dir is a new gait; a bad one stops the CLI naming file and entry."""
    (tmp_path / "extra" / "gait").mkdir(parents=True)
    bad = tmp_path / "extra" / "gait" / "bound.yaml"
    bad.write_text("name: bound\nsequence: [[LH, RH], [LF, RX]]\n")
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "gait_sweep", "--config-dir", str(tmp_path / "extra"), "gait=bound",
                        "train=smoke", f"hydra.run.dir={out}"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120, env=dict(os.environ, HYDRA_FULL_ERROR="0"))
    assert r.returncode == 2, r.stderr
    assert str(bad) in r.stderr and "gait.sequence[1]: unknown leg 'RX'" in r.stderr
    assert not list(out.glob("model_*.pt"))


def trot_tracker(n: int = 1, **over) -> GaitTracker:
    gait = GaitConfig(name="trot", sequence=[["LF", "RH"], ["RF", "LH"]], **over)
    return GaitTracker(gait, n, DT)


def run(tracker: GaitTracker, sets: list[list[bool]]) -> tuple[list[int], list[bool], list[bool]]:
    index, match, live = [], [], []
    for s in sets:
        m, lv = tracker.update(np.array([s]))
        index.append(int(tracker.index[0]))
        match.append(bool(m[0]))
        live.append(bool(lv[0]))
    return index, match, live


def test_free_tracker_advances_only_on_the_next_state():
    t = trot_tracker()
    a, b, four, none = mask("LF", "RH"), mask("RF", "LH"), mask("LF", "RF", "LH", "RH"), mask()
    index, match, live = run(t, [four, a, a, four, none, b, b, a, four, b])
    assert index == [0, 0, 0, 0, 0, 1, 1, 0, 0, 1]
    assert match == [False, True, True, False, False, True, True, True, False, True]
    assert all(live)
    assert int(t.advances[0]) == 3


def test_free_tracker_does_not_skip_unless_allowed():
    gallop = [["RH"], ["LH"], ["LF"], ["RF"]]
    strict = GaitTracker(GaitConfig(name="g", sequence=gallop), 1, DT)
    index, match, _ = run(strict, [mask("RH"), mask("LF"), mask("LH"), mask("LF")])
    assert index == [0, 0, 1, 2]  # LF before LH is out of order: no advance, no reward
    assert match == [True, False, True, True]
    skipping = GaitTracker(GaitConfig(name="g", sequence=gallop, max_skip=1), 1, DT)
    index, match, _ = run(skipping, [mask("RH"), mask("LF"), mask("LH"), mask("RF")])
    assert index == [0, 2, 2, 3]  # LH's beat skipped once; LH later is behind: ignored
    assert match == [True, True, False, True]


def test_parked_tracker_stops_paying():
    t = trot_tracker(max_state_s=0.1)  # 5 policy steps
    a, b = mask("LF", "RH"), mask("RF", "LH")
    index, match, live = run(t, [a] * 8 + [b])
    assert all(match)
    assert live == [True] * 5 + [False] * 3 + [True]  # pays again once it advances
    obs = t.observation()
    assert obs.shape == (1, 9)
    assert obs[0, :4].tolist() == b and obs[0, 4:8].tolist() == a and obs[0, 8] == 0.0


def test_clocked_tracker_follows_the_period():
    t = trot_tracker(mode="clocked", period_s=0.2)  # 10 policy steps per stride, 5 per state
    a = mask("LF", "RH")
    index, match, _ = run(t, [a] * 10)
    assert index == [0, 0, 0, 0, 1, 1, 1, 1, 1, 0]
    assert match == [i == 0 for i in index]
    assert t.observation().shape == (1, 10)
    t.reset(np.array([0]))
    assert t.index[0] == 0 and t.steps[0] == 0


def test_no_gait_is_empty():
    t = GaitTracker(GaitConfig(), 3, DT)
    m, p = t.update(np.ones((3, 4), dtype=bool))
    assert not t.enabled and not m.any() and not p.any() and t.observation().shape == (3, 0)


def test_env_carries_the_gait_reference_and_r_gg(compose):
    from gait_sweep.sim.env import GaitEnv

    env = GaitEnv(compose(["gait=trot", "reward.constants.gait_gate=none"]), num_envs=4, seed=0)
    obs = env.get_observations()["policy"]
    slot = gait_slot(env)
    assert obs.shape == (4, slot.stop) and slot.stop - slot.start == 9
    np.testing.assert_array_equal(obs[:, slot.start:slot.start + 8].numpy(), [mask("LF", "RH") + mask("RF", "LH")] * 4)
    for _ in range(10):
        desired = env.gait.desired().copy()  # what the step is measured against (no advance yet)
        _, _, _, extras = env.step(torch.zeros(4, 12))
        s = env.last_record.signals
        now = env.gait.desired()
        matched = np.all(s.contact == now, axis=1)
        r_gg = gait_generation(s, env.rewards.step_constants)
        assert np.array_equal(r_gg, (matched & s.gait_live).astype(float))  # eq. 15, exact form
        assert np.array_equal(s.gait_desired, now)
        moved = ~np.all(now == desired, axis=1)
        assert np.all(np.all(s.contact[moved] == now[moved], axis=1))  # it only moves onto a matched set
    assert "Metrics/gait_match" in extras["log"]
    assert "gait" in env.rewards.names
    env.close()


def test_env_in_clocked_mode_observes_the_phase(compose):
    from gait_sweep.sim.env import GaitEnv

    env = GaitEnv(compose(["gait=pace", "gait.mode=clocked", "gait.period_s=0.4"]), num_envs=2, seed=0)
    obs = env.get_observations()["policy"].numpy()
    slot = gait_slot(env)
    assert obs.shape == (2, slot.stop) and slot.stop - slot.start == 10
    phase = slice(slot.start + 8, slot.stop)
    np.testing.assert_allclose(obs[:, phase], [[0.0, 1.0]] * 2, atol=1e-6)  # phase 0 after reset
    for _ in range(5):  # a quarter of the 0.4 s stride
        obs = env.step(torch.zeros(2, 12))[0]["policy"].numpy()
    np.testing.assert_allclose(obs[:, phase], [[1.0, 0.0]] * 2, atol=1e-5)
    env.close()


def gait_set(*names: str, **over) -> GaitConfig:
    members = [load_gait(CONF_DIR / "gait" / f"{n}.yaml") for n in names]
    return GaitConfig(name="set", gaits=list(names), members=members, **over)


def test_set_tracker_advances_each_env_on_its_own_gait():
    """Two envs on different gaits, fed the same contact sets, advance independently: the trot env on
    the other diagonal, the pace env on the other lateral pair."""
    t = GaitTracker(gait_set("trot", "pace"), 2, DT)
    t.pin(np.array([0, 1]))
    t.reset(np.arange(2))
    diag_a, diag_b = mask("LF", "RH"), mask("RF", "LH")
    lat_a, lat_b = mask("LF", "LH"), mask("RF", "RH")
    steps = [(diag_a, lat_a), (diag_b, lat_a), (diag_b, lat_b), (diag_a, lat_b)]
    index, match = [], []
    for trot_set, pace_set in steps:
        m, live = t.update(np.array([trot_set, pace_set]))
        index.append(t.index.tolist())
        match.append(m.tolist())
        assert live.all()
    assert index == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert match == [[True, True], [True, True], [True, True], [True, True]]
    obs = t.observation()
    assert obs[0, :4].tolist() == diag_a and obs[1, :4].tolist() == lat_b  # each env's own desired set
    assert obs[0, 4:8].tolist() == diag_b and obs[1, 4:8].tolist() == lat_a  # and its own next one


def test_set_tracker_none_env_never_pays_and_sees_a_zero_slot():
    t = GaitTracker(gait_set("rotary_gallop", "none"), 2, DT)
    t.pin(np.array([0, 1]))
    t.reset(np.arange(2))
    assert t.enabled and t.observation_dim == 9
    matched = []
    for contact in ([mask("RH"), mask()], [mask("LH"), mask()], [mask(), mask()], [mask("LF"), mask()]):
        m, live = t.update(np.array(contact))
        matched.append(bool(m[0]))
        assert not m[1] and live[0] and not live[1]  # the none env: no match, no r_gg, whatever it does
        assert not t.desired()[1].any()
    assert matched == [True, True, False, True] and t.index.tolist() == [2, 0]
    assert np.all(t.observation()[1] == 0.0)


def test_set_draw_follows_the_weights_and_a_single_gait_draws_nothing():
    t = GaitTracker(gait_set("trot", "pace", "none", weights=[1.0, 3.0, 0.0]), 4000, DT,
                    rng=np.random.default_rng(1))
    t.reset(np.arange(4000))
    share = np.bincount(t.member, minlength=3) / 4000
    assert share[2] == 0.0 and abs(share[0] - 0.25) < 0.03 and abs(share[1] - 0.75) < 0.03
    rng = np.random.default_rng(5)
    single = GaitTracker(load_gait(CONF_DIR / "gait" / "trot.yaml"), 8, DT, rng=rng)
    single.reset(np.arange(8))
    assert rng.bit_generator.state == np.random.default_rng(5).bit_generator.state  # no number drawn
    assert single.observation_dim == 9 and not single.cfg.is_set


def test_set_tracker_pins_across_resets():
    t = GaitTracker(gait_set("trot", "pace", "canter"), 3, DT)
    t.pin(np.array([2, 0, 1]))
    t.reset(np.arange(3))
    t.reset(np.array([1]))
    assert t.member.tolist() == [2, 0, 1]


def test_adaptive_draw_favours_the_gait_that_lags():
    """With goal 0.8 and floor 0.1: a member matching every step falls to the floor, one that never
    matches keeps its whole weight, `none` takes their mean; the next draws follow."""
    n = 3000
    t = GaitTracker(gait_set("trot", "pace", "none", adaptive={"goal": 0.8, "floor": 0.1, "rate": 1.0}), n, DT,
                    rng=np.random.default_rng(3))
    t.reset(np.arange(n))
    assert np.allclose(t.draw_probabilities(), 1 / 3)  # nothing run yet: every member counts as untrained
    t.member[:] = np.repeat([0, 1, 2], n // 3)
    t.update(np.array([mask("LF", "RH")] * n))  # a trot beat: the trot envs match, pace and none do not
    np.testing.assert_allclose(t.running_match[:2], [1.0, 0.0])
    expected = np.array([0.1, 1.0, 0.55]) / 1.65
    np.testing.assert_allclose(t.draw_probabilities(), expected)
    t.reset(np.arange(n))
    assert np.abs(np.bincount(t.member, minlength=3) / n - expected).max() < 0.03


def test_adaptive_draw_averages_over_steps_and_learns_nothing_when_pinned():
    t = GaitTracker(gait_set("trot", "pace", adaptive={"goal": 0.5, "rate": 0.5}), 2, DT)
    t.reset(np.arange(2))
    t.member[:] = [0, 1]
    for contact in ([mask("LF", "RH"), mask("LF", "LH")], [mask(), mask()]):  # match, then a flight
        t.update(np.array(contact))
    np.testing.assert_allclose(t.running_match, [0.5, 0.5])  # 1, then 1 + 0.5 (0 - 1)
    np.testing.assert_allclose(t.draw_probabilities(), [0.5, 0.5])  # both at the goal: the floor each
    pinned = GaitTracker(gait_set("trot", "pace", adaptive={"goal": 0.5}), 2, DT)
    pinned.pin(np.array([0, 1]))
    pinned.update(np.array([mask("LF", "RH"), mask("LF", "LH")]))
    assert np.isnan(pinned.running_match).all()


def test_staged_draw_switches_weights_at_its_iterations():
    from gait_sweep.config.gait import DrawStage

    gait = gait_set("trot", "pace", stages=[DrawStage(0, [0.0, 1.0]), DrawStage(200, [1.0, 1.0])])
    t = GaitTracker(gait, 2000, DT, rng=np.random.default_rng(2))
    for it, share in ((0, 0.0), (199, 0.0), (200, 0.5), (650, 0.5)):
        t.set_iteration(it)
        t.reset(np.arange(2000))
        assert abs(np.mean(t.member == 0) - share) < 0.04, it
    assert gait.draw_weights_at(10) == [0.0, 1.0] and gait.draw_weights_at(300) == [0.5, 0.5]


def test_training_calls_the_staged_draw_each_iteration(compose):
    from gait_sweep.run.train import training_schedules
    from gait_sweep.sim.env import GaitEnv

    cfg = compose(["gait=all", "gait.gaits=[trot,pace]",
                   "gait.stages=[{from_iteration: 0, weights: [0, 1]}, {from_iteration: 3, weights: [1, 0]}]"])
    env = GaitEnv(cfg, num_envs=8, seed=0)
    (hook,) = training_schedules(cfg, env)
    hook(2)
    assert env.gait.weights.tolist() == [0.0, 1.0]
    hook(3)
    assert env.gait.weights.tolist() == [1.0, 0.0]
    env.close()


def test_a_parked_tracker_still_scales_the_reward_by_its_gait_error(compose):
    """gait_error_sigma judges the feet against the tracker's state even once r_gg stops paying (parked):
    a policy that never follows the sequence keeps its reward scaled down."""
    import torch

    from gait_sweep.sim.env import GaitEnv

    cfg = compose(["gait=trot", "reward.constants.gait_error_sigma=0.25", "gait.max_state_s=0.04"])
    env = GaitEnv(cfg, num_envs=2, seed=0)
    for _ in range(5):  # standing still: the trot's tracker never advances and parks after 0.04 s
        env.step(torch.zeros(2, 12))
    s = env.last_record.signals
    assert s.gait_set.all() and not s.gait_live.any()
    env.close()
    none = GaitEnv(compose(["gait=none"]), num_envs=2, seed=0)
    none.step(torch.zeros(2, 12))
    assert not none.last_record.signals.gait_set.any()
    none.close()


def test_training_switches_the_tracking_gate_on_at_its_iteration(compose):
    from gait_sweep.run.train import training_schedules
    from gait_sweep.sim.env import GaitEnv

    cfg = compose(["gait=trot", "reward.constants.gait_gate_from_iteration=3"])
    assert cfg.reward.constants.gait_gate == "tracking"
    env = GaitEnv(cfg, num_envs=4, seed=0)
    (hook,) = training_schedules(cfg, env)
    hook(2)
    assert env.rewards.step_constants.gait_gate == "none"
    hook(3)
    assert env.rewards.step_constants.gait_gate == "tracking"
    assert training_schedules(compose(["gait=trot"]), env) == ()  # from iteration 0: no schedule
    env.close()
    ramped = compose(["gait=trot", "reward.constants.gait_gate_ramp_iterations=2"])
    env = GaitEnv(ramped, num_envs=4, seed=0)
    (hook,) = training_schedules(ramped, env)
    for it, floor in ((0, 0.5), (1, 0.0), (2, 0.0)):  # ramped in from iteration 0 over two iterations
        hook(it)
        assert (env.rewards.step_constants.gait_gate, env.rewards.step_constants.gait_gate_floor) == ("tracking", floor)
    env.close()


@pytest.mark.parametrize("over, message", [
    (["gait=all", "gait.weights=[1,2]"], "gait.weights: one weight per entry"),
    (["gait=all", "gait.stages=[{from_iteration: 0, weights: [1]}]"], "gait.stages[0].weights: one weight per entry"),
    (["gait=all", "gait.stages=[{from_iteration: 5, weights: [1,1,1,1,1,1]}, {from_iteration: 5, weights: [1,1,1,1,1,1]}]"],
     "gait.stages[1].from_iteration: iterations must rise"),
    (["gait=all", "gait.stages=[{from_iteration: 0, weights: [0,0,0,0,0,0]}]"], "gait.stages[0].weights: non-negative"),
    (["gait=trot", "gait.stages=[{from_iteration: 0, weights: [1]}]"], "gait.stages: a staged draw is for a gait set"),
    (["gait=trot", "gait.adaptive.goal=0.8"], "gait.adaptive.goal: an adaptive draw is for a gait set"),
    (["gait=all", "gait.adaptive.goal=1.5"], "gait.adaptive.goal: must be in [0, 1]"),
    (["gait=all", "gait.adaptive.goal=0.8", "gait.adaptive.floor=0"], "gait.adaptive.floor: must be in (0, 1]"),
    (["gait=all", "gait.gaits=[trot,trot]"], "gait.gaits: a gait is listed twice"),
    (["gait=all", "gait.gaits=[trot,nope]"], "gait.gaits[1]: no gait file nope.yaml"),
    (["gait=all", "gait.gaits=[trot,all]"], "gait.gaits[1]:"),
    (["gait=all", "gait.weights=[0,0,0,0,0,0]"], "gait.weights: non-negative, not all zero"),
])
def test_bad_gait_sets_name_the_field(compose, over, message):
    with pytest.raises(ConfigError) as err:
        compose(over)
    assert message in str(err.value)


def test_env_over_a_gait_set_pays_r_gg_per_env_and_logs_per_gait(compose):
    """In the env, every env follows its own drawn gait: r_gg only where the env has a reference, the
    gait slot zero for `none` envs, and a metric per gait for TensorBoard."""
    import torch

    from gait_sweep.sim.env import GaitEnv

    env = GaitEnv(compose(["gait=all", "reward.constants.gait_gate=none"]), num_envs=64, seed=0)
    slot = gait_slot(env)
    assert env.obs_dim == slot.stop and slot.stop - slot.start == 9
    assert set(env.gait.member.tolist()) == set(range(6))  # 64 draws over 6 gaits hit every one
    none = env.gait.names.index("none")
    logged = {}
    for _ in range(30):
        obs, _, _, extras = env.step(torch.zeros(64, 12))
        rec = env.last_record
        on_none = env.gait.member == none
        assert np.all(obs["policy"][torch.as_tensor(on_none), slot].numpy() == 0.0)
        assert np.all(rec.rewards["gait"][on_none] == 0.0)  # measured before resets: same members
        logged.update(extras["log"])
    assert "Gait/trot/gait_match" in logged and "Gait/none/lin_vel_error" in logged
    assert "Gait/none/gait_match" not in logged and "Gait/trot/draw_share" not in logged  # fixed draw
    env.close()


def test_a_sets_members_are_tracked_in_its_mode(compose):
    """gait.mode (and the clocked stride period) of a set reaches every member: one policy, one slot."""
    from gait_sweep.sim.env import GaitEnv

    cfg = compose(["gait=all", "gait.mode=clocked", "gait.period_s=0.4"])
    assert {(m.mode, m.period_s) for m in cfg.gait.members} == {("clocked", 0.4)}
    env = GaitEnv(cfg, num_envs=12, seed=0)
    slot = gait_slot(env)
    assert env.gait.mode == "clocked" and slot.stop - slot.start == 10  # sin and cos of the phase
    env.close()


def test_env_with_an_adaptive_draw_logs_each_gaits_share(compose):
    import torch

    from gait_sweep.sim.env import GaitEnv

    env = GaitEnv(compose(["gait=all", "gait.adaptive.goal=0.8"]), num_envs=32, seed=0)
    for _ in range(3):
        log = env.step(torch.zeros(32, 12))[3]["log"]
    shares = [log[f"Gait/{name}/draw_share"] for name in env.gait.names]
    assert abs(sum(shares) - 1.0) < 1e-9 and not np.isnan(env.gait.running_match[:-1]).any()
    env.close()


def test_a_gait_swapped_in_for_evaluation_is_tracked_as_the_run_tracks_its_own(tmp_path):
    from gait_sweep.config import compose_config
    from gait_sweep.run.evaluate import apply_gait_override

    examples = Path(__file__).resolve().parents[1] / "examples"
    clocked_set = compose_config(["control=torque", "gait=all", "gait.gaits=[trot,pace]"])
    member = apply_gait_override(clocked_set, "bound", examples).gait.members[0]
    assert member.name == "bound" and (member.mode, member.period_s) == ("clocked", clocked_set.gait.period_s)
    single = apply_gait_override(compose_config(["control=torque", "gait=trot"]), "bound", examples).gait
    assert (single.mode, single.period_s) == ("clocked", 0.3)
    (tmp_path / "gait").mkdir()
    (tmp_path / "gait" / "free_bound.yaml").write_text("name: free_bound\nmode: free\nsequence: [[LH, RH], [LF, RF]]\n")
    stated = apply_gait_override(compose_config(["control=torque", "gait=trot"]), "free_bound", tmp_path).gait
    assert stated.mode == "free"  # a single gait's file that states its timing keeps it, as at training
    assert apply_gait_override(compose_config(["control=pd", "gait=trot"]), "bound", examples).gait.mode == "free"
