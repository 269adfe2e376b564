"""The speed-curve analysis on synthetic curves: crossovers found where they are, none where there is
none, noise does not make crossings; minima and the cheapest gait per speed."""

import numpy as np
import pandas as pd
import pytest

from analysis.compute.speedcurve import cheapest, crossings, curves, minima

V = np.arange(0.25, 3.01, 0.25)


def test_a_known_crossing_is_found_and_interpolated():
    d = 0.4 * (V - 1.6)  # a dearer than b above 1.6 m/s
    (c,) = crossings(V, d)
    assert c.speed == pytest.approx(1.6) and (c.lo, c.hi) == (1.5, 1.75) and c.sign_before == -1


def test_no_crossing_when_one_curve_stays_below():
    assert crossings(V, 0.2 + 0.1 * V) == [] and crossings(V, -0.5 * np.ones_like(V)) == []


def test_noise_within_its_standard_error_decides_nothing():
    rng = np.random.default_rng(0)
    se = np.full_like(V, 0.05)
    flat = rng.normal(0.0, 0.03, V.size)  # equal curves: every point within one SE of zero
    assert crossings(V, flat, se) == []
    noisy = 0.4 * (V - 1.6) + rng.normal(0.0, 0.03, V.size)
    found = crossings(V, noisy, se)
    assert len(found) == 1 and found[0].lo <= 1.6 <= found[0].hi and abs(found[0].speed - 1.6) < 0.25
    # without the noise model the same curve may cross back and forth; with it, once
    assert len(crossings(V, noisy, se * 0)) >= 1


def test_undecided_points_widen_the_interval():
    d = np.array([-1.0, -0.5, 0.01, 0.02, 0.6, 1.0])
    v = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    (c,) = crossings(v, d, np.full(6, 0.1))
    assert (c.lo, c.hi) == (1.0, 2.5) and 1.0 < c.speed < 1.5


def _episodes(gaits: dict, seeds=(0, 1), per=3, match=0.9, rng=None) -> pd.DataFrame:
    rng = rng or np.random.default_rng(1)
    rows = []
    for gait, f in gaits.items():
        for seed in seeds:
            for vx in V:
                for k in range(per):
                    rows.append({"mode": "soft", "action": "pd", "gait": gait, "seed": seed, "vx_cmd": vx, "episode": k,
                                 "success": True, "cot": f(vx) + rng.normal(0, 0.01), "mean_forward_speed": vx,
                                 "gait_match": match})
    return pd.DataFrame(rows)


def test_minima_cheapest_gait_and_crossover_of_two_u_shaped_curves():
    walk = lambda v: 0.5 + 0.4 * (v - 1.0) ** 2  # noqa: E731 - cheapest near 1 m/s
    run = lambda v: 0.6 + 0.2 * (v - 2.25) ** 2  # noqa: E731 - cheapest near 2.25 m/s
    curve = curves(_episodes({"trot": walk, "pace": run}))
    m = minima(curve).set_index("gait")
    assert m.loc["trot", "min_cot_speed"] == 1.0 and m.loc["pace", "min_cot_speed"] == 2.25
    assert m.loc["trot", "speed_lo"] <= 1.0 <= m.loc["trot", "speed_hi"]
    best, cross = cheapest(curve)
    by_speed = best.set_index("vx_cmd")["cheapest"]
    assert by_speed[0.5] == "trot" and by_speed[3.0] == "pace"
    (row,) = cross.itertuples()
    exact = (-0.1 + np.sqrt(0.1 ** 2 + 4 * 0.2 * 0.7125)) / (2 * 0.2)  # walk(v) = run(v): 0.2 v^2 + 0.1 v - 0.7125 = 0
    assert row.cheaper_below == "trot" and row.cheaper_above == "pace" and row.speed_lo <= exact <= row.speed_hi
    assert row.speed == pytest.approx(exact, abs=0.03)


def test_a_point_that_is_not_its_gait_is_marked_and_left_out():
    curve = curves(_episodes({"trot": lambda v: 0.5 + 0 * v}, match=0.4))
    assert curve["low_match"].all() and cheapest(curve)[0].empty
    (row,) = minima(curve).itertuples()  # the gait is still listed, with no valid point
    assert row.edge == "none" and row.speeds == 0 and np.isnan(row.min_cot_speed)


def test_a_minimum_needs_valid_points_on_both_sides_and_the_commanded_speed():
    falling = _episodes({"rotary_gallop": lambda v: 1.2 - 0.2 * v})  # cheapest at the fastest point
    (row,) = minima(curves(falling)).itertuples()
    assert row.min_cot_speed == 3.0 and row.edge == "highest"
    # a U whose slow points run 40% fast: they do not count, so its minimum sits at the slowest valid one
    u = _episodes({"trot": lambda v: 0.3 + 0.4 * (v - 0.5) ** 2})
    u.loc[u["vx_cmd"] <= 0.5, "mean_forward_speed"] *= 1.4
    curve = curves(u)
    assert curve.set_index("vx_cmd")["off_speed"].to_dict()[0.5] and not curve["off_speed"].iloc[-1]
    (row,) = minima(curve).itertuples()
    assert row.min_cot_speed == 0.75 and row.edge == "lowest" and row.speeds == len(V) - 2
    inside = minima(curves(_episodes({"trot": lambda v: 0.3 + 0.4 * (v - 1.5) ** 2}))).iloc[0]
    assert inside["min_cot_speed"] == 1.5 and inside["edge"] == ""


def test_the_tables_name_every_gait_and_put_no_crossover_in_its_column():
    from analysis.render.speedcurve import markdown

    curve = curves(_episodes({"trot": lambda v: 0.3 + 0.05 * v, "pace": lambda v: 0.5 + 0 * v}, match=0.9))
    low = curves(_episodes({"canter": lambda v: 0.5 + 0 * v}, match=0.4))
    lines = markdown({"signed": pd.concat([curve, low])}, {"trot": "Trot", "pace": "Pace", "canter": "Canter"})
    text = "\n".join(lines)
    assert "| signed | soft, pd | Canter | no valid point | - | - | 0 |" in text
    assert "| signed | soft, pd | Trot | 0.25 (at the slowest valid point: may fall further below it) |" in text
    assert "| signed | soft, pd | - | - | none (one gait cheapest at every valid speed" in text


@pytest.mark.parametrize("speeds, message", [
    ("[]", "eval.speeds: an empty speed grid"),
    ("[0.5, -1.0]", "eval.speeds[1]: a forward speed must be a finite number > 0 m/s, got -1.0"),
    ("[0.0]", "eval.speeds[0]: a forward speed must be a finite number > 0 m/s"),
    ("[.nan]", "eval.speeds[0]: a forward speed must be a finite number > 0 m/s"),
])
def test_a_bad_speed_grid_is_refused_naming_the_file_and_field(tmp_path, compose, speeds, message):
    from gait_sweep.config import ConfigError, EvalConfig
    from gait_sweep.config.composed import load_group_file

    preset = tmp_path / "my_sweep.yaml"
    preset.write_text(f"speeds: {speeds}\nnum_envs: 2\n")
    with pytest.raises(ConfigError) as err:
        load_group_file(preset, EvalConfig, "eval")
    assert str(err.value).startswith(f"{preset}: ") and message in str(err.value)
    with pytest.raises(ConfigError, match=r"^command-line override eval\.speeds="):
        compose(["eval=speed_sweep", "eval.speeds=" + speeds.replace(" ", "").replace(".nan", "nan")])


def test_the_speed_sweep_preset_is_the_issue_grid(compose):
    ev = compose(["eval=speed_sweep"]).eval
    assert ev.speeds == [0.25 * k for k in range(1, 13)] and ev.num_envs == 3 and ev.duration_s == 10.0
    assert ev.grid[0] == [0.25, 0.0, 0.0] and ev.aborts.aborts == ["wrong_contact", "height", "yaw_60"]
    assert compose([]).eval.speeds is None and compose([]).eval.grid == compose([]).eval.commands


def test_froude_number_and_the_robots_hip_height(compose):
    from analysis.compute.speedcurve import froude
    from gait_sweep.sim.robot import hip_height

    assert float(froude(2.0, 0.5)) == pytest.approx(4.0 / (9.81 * 0.5))
    cfg = compose([])
    h = hip_height(cfg.robot, cfg.env)
    assert 0.4 < h < cfg.robot.standing_pose.base_height + 0.05  # the HFE axes sit near the base, above the feet
