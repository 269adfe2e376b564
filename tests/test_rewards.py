from __future__ import annotations

import numpy as np
import pytest

from gait_sweep.config import ConfigError, RewardConfig, RewardConstants
from gait_sweep.config.reward import RewardWeights
from gait_sweep.mdp import rewards as R

DT = 0.02
K = R.per_step(RewardConstants(), DT)  # the paper's constants, as one policy step uses them


def signals(n: int = 2, **over) -> R.Signals:
    z3, z12, z4 = np.zeros((n, 3)), np.zeros((n, 12)), np.zeros((n, 4))
    base = dict(
        dt=DT, base_lin_vel=z3.copy(), lin_vel_cmd=z3.copy(), base_ang_vel=z3.copy(), ang_vel_cmd=z3.copy(),
        joint_torque=z12.copy(), prev_joint_torque=z12.copy(), joint_vel=z12.copy(), prev_joint_vel=z12.copy(),
        foot_height=z4.copy(), foot_vel=np.zeros((n, 4, 3)), contact=np.ones((n, 4), dtype=bool),
        touchdown=np.zeros((n, 4), dtype=bool), air_time=z4.copy(), roll=np.zeros(n), pitch=np.zeros(n),
        base_height=np.full(n, 0.56), base_height_target=0.56, base_vz=np.zeros(n), prev_base_vz=np.zeros(n),
        gait_desired=np.zeros((n, 4), dtype=bool), gait_next=np.zeros((n, 4), dtype=bool),
        gait_live=np.zeros(n, dtype=bool), gait_state_time=np.zeros(n),
    )
    base.update(over)
    base.setdefault("gait_set", base["gait_live"])
    return R.Signals(**base)


def test_logistic_kernel_range():
    x = np.linspace(-30, 30, 10001)
    lk = R.logistic_kernel(x)
    assert lk.min() == pytest.approx(-0.25) and R.logistic_kernel(np.array([0.0]))[0] == -0.25
    assert np.all(lk < 0) and np.all(lk >= -0.25)
    assert R.logistic_kernel(np.array([1.0]))[0] == pytest.approx(-1 / (np.e + 2 + 1 / np.e))
    assert np.isfinite(R.logistic_kernel(np.array([1e6]))).all()


def test_lin_vel_tracking_paper_constants_are_nearly_flat():
    s = signals(base_lin_vel=np.array([[1.0, 0, 0], [0.0, 0, 0]]), lin_vel_cmd=np.array([[1.0, 0, 0], [3.0, 0, 0]]))
    r = R.lin_vel_tracking(s, K)
    assert r[0] == pytest.approx(-10 * DT * -0.25)  # zero error: c_v1 * LK(0)
    x = 4 * DT * 3.0  # |c_v2 dt * err| with err 3 m/s
    assert r[1] == pytest.approx(-10 * DT * -1 / (np.exp(x) + 2 + np.exp(-x)))
    assert 130 * (r[0] - r[1]) < 0.1  # the documented flatness


def test_lin_vel_tracking_plain_scale():
    k = R.per_step(RewardConstants(v_scale_dt=False), DT)
    s = signals(base_lin_vel=np.array([[0.0, 0, 0]]), lin_vel_cmd=np.array([[1.0, 0, 0]]))
    assert R.lin_vel_tracking(s, k)[0] == pytest.approx(-10 * DT * -1 / (np.exp(4) + 2 + np.exp(-4)))


def test_ang_vel_tracking():
    s = signals(n=1, base_ang_vel=np.array([[0.3, 0.0, 0.4]]))  # |err| = 0.5
    assert R.ang_vel_tracking(s, K)[0] == pytest.approx(-6 * DT * -1 / (np.exp(0.5) + 2 + np.exp(-0.5)))


def test_joint_torque_and_speed():
    tau = np.zeros((1, 12))
    tau[0, :3] = [10.0, -20.0, 5.0]
    qd = np.zeros((1, 12))
    qd[0, 5] = 3.0
    s = signals(n=1, joint_torque=tau, joint_vel=qd)
    assert R.joint_torque(s, K)[0] == pytest.approx(0.0005 * DT * 525.0)
    assert R.joint_speed(s, K)[0] == pytest.approx(0.003 * DT * 9.0)


def test_foot_clearance_swing_feet_only():
    contact = np.array([[True, False, True, True]])
    height = np.array([[0.0, 0.04, 0.3, 0.0]])  # the stance feet's heights must not count
    vel = np.zeros((1, 4, 3))
    vel[0, 1] = [0.6, 0.8, 0.0]
    s = signals(n=1, contact=contact, foot_height=height, foot_vel=vel)
    assert R.foot_clearance(s, K)[0] == pytest.approx(0.1 * DT * ((0.1 - 0.04) ** 2 - 1.0))
    prod = R.per_step(RewardConstants(foot_clearance_form="product"), DT)
    assert R.foot_clearance(s, prod)[0] == pytest.approx(0.1 * DT * (0.1 - 0.04) ** 2 * 1.0)


def test_foot_slip_stance_feet_only():
    contact = np.array([[True, False, False, False]])
    vel = np.zeros((1, 4, 3))
    vel[0, 0] = [0.1, 0.2, 0.0]
    vel[0, 1] = [5.0, 0, 0]
    s = signals(n=1, contact=contact, foot_vel=vel)
    assert R.foot_slip(s, K)[0] == pytest.approx(2.0 * DT * 0.05)


def test_smoothness():
    tau, tau0 = np.full((1, 12), 2.0), np.full((1, 12), 1.0)
    qd, qd0 = np.full((1, 12), 0.5), np.zeros((1, 12))
    s = signals(n=1, joint_torque=tau, prev_joint_torque=tau0, joint_vel=qd, prev_joint_vel=qd0)
    assert R.smoothness(s, K)[0] == pytest.approx(0.04 * DT * 12 * (1.0 + 0.25))


def test_body_orientation():
    s = signals(n=1, roll=np.array([-0.1]), pitch=np.array([0.2]), base_height=np.array([0.46]))
    assert R.body_orientation(s, K)[0] == pytest.approx(0.04 * DT * (0.1 + 0.2 + 0.01))


def test_air_time_paid_at_touchdown():
    touchdown = np.array([[True, True, False, False]])
    t = np.array([[0.3, 2.0, 0.9, 0.0]])  # third foot has not landed: no pay
    s = signals(n=1, touchdown=touchdown, air_time=t)
    expected = 2.0 * DT * ((0.3 - 0.5) + (2.0 - 0.5 - np.exp(2.0)))
    assert R.air_time(s, K)[0] == pytest.approx(expected)


def test_body_z_acceleration():
    s = signals(n=2, base_vz=np.array([0.1, -0.2]), prev_base_vz=np.array([0.0, 0.0]))
    np.testing.assert_allclose(R.body_z_acceleration(s, K), [0.1 / DT, 0.2 / DT])


def test_table_weights_and_switch_off():
    cfg = RewardConfig()
    cfg.weights.joint_torque = 0.0
    table = R.RewardTable(cfg, DT)
    tau = np.full((1, 12), 10.0)
    s = signals(n=1, joint_torque=tau, base_lin_vel=np.zeros((1, 3)))
    total, terms = table.compute(s)
    assert terms["joint_torque"][0] == 0.0
    assert terms["lin_vel"][0] == pytest.approx(130 * -10 * DT * -0.25)
    assert total[0] == pytest.approx(sum(v[0] for v in terms.values()))
    assert table.names == [t.name for t in R.TERMS]


def test_gait_generation_exact_and_per_foot():
    desired = np.array([[True, False, False, True]] * 3)  # trot's first beat, LF + RH
    contact = np.array([[True, False, False, True], [True, True, False, True], [True, False, False, True]])
    s = signals(3, contact=contact, gait_desired=desired, gait_live=np.array([True, True, False]))
    assert R.gait_generation(s, K).tolist() == [1.0, 0.0, 0.0]  # eq. 15; parked (not live) pays nothing
    per_foot = RewardConstants(gait_form="per_foot")
    assert R.gait_generation(s, per_foot).tolist() == [1.0, 0.75, 0.0]
    assert R.gait_generation(signals(3), K).tolist() == [0.0, 0.0, 0.0]  # no gait
    signed = RewardConstants(gait_form="signed")
    assert R.gait_generation(s, signed).tolist() == [1.0, 0.5, 0.0]
    stand = signals(2, contact=np.ones((2, 4), dtype=bool), gait_desired=desired[:2],
                    gait_live=np.array([True, True]))
    assert R.gait_generation(stand, signed).tolist() == [0.0, 0.0]  # a four-foot stand earns nothing
    opposite = signals(1, contact=~desired[:1], gait_desired=desired[:1], gait_live=np.array([True]))
    assert R.gait_generation(opposite, signed).tolist() == [-1.0]


def test_global_scale_multiplies_every_term_and_the_total():
    s = signals(n=1, joint_torque=np.full((1, 12), 10.0), base_lin_vel=np.array([[0.3, 0.0, 0.0]]))
    base_total, base_terms = R.RewardTable(RewardConfig(), DT).compute(s)
    scaled = RewardConfig()
    scaled.scale = 0.1
    total, terms = R.RewardTable(scaled, DT).compute(s)
    assert total[0] == pytest.approx(0.1 * base_total[0])
    for name in terms:
        assert terms[name][0] == pytest.approx(0.1 * base_terms[name][0])


def test_tracking_gate_scales_the_gait_reward_by_the_normalised_kernel():
    desired = np.array([[True, False, False, True]] * 3)
    vel = np.array([[1.0, 0, 0], [0.8, 0, 0], [0.0, 0, 0]])
    cmd = np.array([[1.0, 0, 0]] * 3)
    s = signals(3, contact=desired.copy(), gait_desired=desired, gait_live=np.ones(3, dtype=bool),
                base_lin_vel=vel, lin_vel_cmd=cmd)
    gated = RewardConstants(c_v2=-5.0, v_scale_dt=False, gait_gate="tracking")
    r = R.gait_generation(s, gated)
    assert r[0] == pytest.approx(1.0)  # on the reference at the commanded speed: the full reward
    assert r[1] == pytest.approx(R.logistic_kernel(np.array([1.0]))[0] / -0.25)  # 0.2 m/s slow: error scale 5
    assert r[2] < 0.03  # in the reference set but standing still at a 1 m/s command: next to nothing
    assert R.gait_generation(s, RewardConstants(c_v2=-5.0, v_scale_dt=False)).tolist() == [1.0, 1.0, 1.0]


def test_the_tracking_gate_is_off_before_its_iteration_and_on_from_it():
    desired = np.array([[True, False, False, True]] * 2)
    s = signals(2, contact=desired.copy(), gait_desired=desired, gait_live=np.ones(2, dtype=bool),
                base_lin_vel=np.array([[1.0, 0, 0], [0.0, 0, 0]]), lin_vel_cmd=np.array([[1.0, 0, 0]] * 2))
    cfg = RewardConfig()
    cfg.constants = RewardConstants(c_v2=-5.0, v_scale_dt=False, gait_gate="tracking", gait_gate_from_iteration=300)
    table = R.RewardTable(cfg, DT)
    gated = table.compute(s)[1]["gait"]
    assert gated[0] > 0 and gated[1] < 0.03 * gated[0]  # as configured (selection, evaluation): gated
    for it, standing_pays_fully in ((0, True), (299, True), (300, False), (650, False)):
        table.set_iteration(it)
        gait = table.compute(s)[1]["gait"]
        assert gait[0] == pytest.approx(gated[0])  # on the reference at the commanded speed: the same either way
        assert bool(gait[1] == pytest.approx(gait[0])) is standing_pays_fully, it
    with pytest.raises(ConfigError, match="reward.constants.gait_gate_from_iteration: must be >= 0"):
        RewardConstants(gait_gate="tracking", gait_gate_from_iteration=-1)


def test_a_ramped_gate_lowers_the_ungated_share_linearly_to_its_floor():
    desired = np.array([[True, False, False, True]] * 2)
    s = signals(2, contact=desired.copy(), gait_desired=desired, gait_live=np.ones(2, dtype=bool),
                base_lin_vel=np.array([[1.0, 0, 0], [0.0, 0, 0]]), lin_vel_cmd=np.array([[1.0, 0, 0]] * 2))
    cfg = RewardConfig()
    cfg.constants = RewardConstants(c_v2=-5.0, v_scale_dt=False, gait_gate="tracking", gait_gate_from_iteration=100,
                                    gait_gate_ramp_iterations=4, gait_gate_floor=0.2)
    table = R.RewardTable(cfg, DT)
    running = table.compute(s)[1]["gait"][0]
    standing_gated = (table.compute(s)[1]["gait"][1] / running - 0.2) / 0.8  # as configured: the gate's own share
    assert standing_gated < 0.03
    # standing in the reference set: all of r_gg before iteration 100, then 1 - (j + 1) / 4 of the
    # way down to the floor at iteration 100 + j, the floor (plus the gate's bit) from iteration 103 on
    for it, ungated in ((0, 1.0), (99, 1.0), (100, 0.8), (101, 0.6), (102, 0.4), (103, 0.2), (650, 0.2)):
        table.set_iteration(it)
        gait = table.compute(s)[1]["gait"]
        assert gait[0] == pytest.approx(running), it  # at the commanded speed: the same at every iteration
        expected = 1.0 if ungated == 1.0 else ungated + (1.0 - ungated) * standing_gated
        assert gait[1] / running == pytest.approx(expected), it
    with pytest.raises(ConfigError, match="reward.constants.gait_gate_ramp_iterations: must be >= 0"):
        RewardConstants(gait_gate="tracking", gait_gate_ramp_iterations=-1)


def test_a_floor_under_the_tracking_gate_pays_its_share_at_any_speed():
    desired = np.array([[True, False, False, True]] * 4)
    contact = desired.copy()
    contact[3] = [True, True, False, True]  # one foot wrong: the exact form pays nothing, floor or not
    s = signals(4, contact=contact, gait_desired=desired, gait_live=np.ones(4, dtype=bool),
                base_lin_vel=np.array([[1.0, 0, 0], [0.8, 0, 0], [0.0, 0, 0], [1.0, 0, 0]]),
                lin_vel_cmd=np.array([[1.0, 0, 0]] * 4))
    plain = R.gait_generation(s, RewardConstants(c_v2=-5.0, v_scale_dt=False, gait_gate="tracking"))
    floored = R.gait_generation(s, RewardConstants(c_v2=-5.0, v_scale_dt=False, gait_gate="tracking",
                                                   gait_gate_floor=0.25))
    assert floored[0] == pytest.approx(1.0)  # at the commanded speed the floor changes nothing
    assert floored[1] == pytest.approx(0.25 + 0.75 * plain[1])  # 0.2 m/s slow: the floor plus the gate's share
    assert 0.25 <= floored[2] < 0.25 + 0.03  # standing in the reference set: the floor, next to nothing more
    assert floored[3] == 0.0
    with pytest.raises(ConfigError, match=r"reward.constants.gait_gate_floor: must be in \[0, 1\)"):
        RewardConstants(gait_gate="tracking", gait_gate_floor=1.0)
    with pytest.raises(ConfigError, match="reward.constants.gait_gate_floor"):
        RewardConstants(gait_gate="tracking", gait_gate_floor=float("nan"))


def test_the_linear_gate_pays_the_gait_in_proportion_to_the_share_of_the_command_run():
    desired = np.array([[True, False, False, True]] * 6)
    vel = np.array([[2.0, 0, 0], [1.0, 0, 0], [0.0, 0, 0], [3.0, 0, 0], [0.1, 0, 0], [0.0, 0, 0]])
    cmd = np.array([[2.0, 0, 0], [2.0, 0, 0], [2.0, 0, 0], [2.0, 0, 0], [0.0, 0, 0], [0.2, 0, 0]])
    s = signals(6, contact=desired.copy(), gait_desired=desired, gait_live=np.ones(6, dtype=bool),
                base_lin_vel=vel, lin_vel_cmd=cmd)
    r = R.gait_generation(s, RewardConstants(gait_gate="linear"))
    # at the command: all of it; half the command: half; standing or 50% too fast: a share of the error
    assert r[:4].tolist() == pytest.approx([1.0, 0.5, 0.0, 0.5])
    # slow commands are judged against MIN_JUDGED_SPEED: 0.1 m/s off a standstill command costs 0.2
    assert r[4] == pytest.approx(1.0 - 0.1 / R.MIN_JUDGED_SPEED)
    assert r[5] == pytest.approx(1.0 - 0.2 / R.MIN_JUDGED_SPEED)
    tracking = R.gait_generation(s, RewardConstants(c_v2=-8.0, v_scale_dt=False, gait_gate="tracking"))
    assert tracking[1] < 0.002  # eq. 5's sharp kernel pays next to nothing at half the command
    floored = R.gait_generation(s, RewardConstants(gait_gate="linear", gait_gate_floor=0.2))
    assert floored[:4].tolist() == pytest.approx([1.0, 0.6, 0.2, 0.6])


def test_a_gait_error_scales_every_reward_term_down_and_leaves_the_costs():
    desired = np.array([[True, False, False, True]] * 4)
    contact = desired.copy()
    contact[1] = [True, True, False, True]  # one foot of four wrong
    contact[2] = ~desired[2]  # every foot wrong
    contact[3] = ~desired[3]
    gait_set = np.array([True, True, True, False])  # the last: no gait, never scaled
    live = np.array([True, False, True, False])  # a parked tracker (the second) still scales
    s = signals(4, contact=contact, gait_desired=desired, gait_live=live, gait_set=gait_set,
                lin_vel_cmd=np.array([[1.0, 0, 0]] * 4),
                base_lin_vel=np.array([[0.9, 0, 0]] * 4), joint_torque=np.full((4, 12), 5.0))
    k = RewardConstants(gait_error_sigma=0.25)
    assert R.gait_error_factor(s, k).tolist() == pytest.approx([1.0, np.exp(-1.0), np.exp(-4.0), 1.0])
    assert R.gait_error_factor(s, RewardConstants()).tolist() == [1.0] * 4  # sigma 0: off
    plain = R.RewardTable(RewardConfig(), DT).compute(s)[1]
    scaled = R.RewardTable(RewardConfig(constants=k), DT).compute(s)[1]
    factor = np.array([1.0, np.exp(-1.0), np.exp(-4.0), 1.0])
    for term in R.TERMS:
        expected = plain[term.name] * factor if term.kind == R.REWARD else plain[term.name]
        assert scaled[term.name] == pytest.approx(expected), term.name
    assert np.all(plain["lin_vel"] > 0) and np.all(plain["joint_torque"] < 0)  # both kinds are exercised
    with pytest.raises(ConfigError, match="reward.constants.gait_error_sigma: must be >= 0"):
        RewardConstants(gait_error_sigma=-0.1)


def test_a_transition_tolerant_gait_error_spares_the_overlaps_and_flights_between_two_beats():
    lf_rh, rf_lh = [True, False, False, True], [False, True, True, False]  # a trot's two beats
    contact = np.array([[True] * 4,  # the four-foot overlap between them
                        [False] * 4,  # the flight between them
                        [True, True, False, True],  # three feet: one off the overlap
                        [True, False, False, False],  # one foot of the beat lifted early: one off
                        rf_lh])  # the next beat before the tracker moved: every foot off the set
    desired, nxt = np.array([lf_rh] * 5), np.array([rf_lh] * 5)
    s = signals(5, contact=contact, gait_desired=desired, gait_next=nxt, gait_live=np.ones(5, dtype=bool))
    on_set = R.gait_error_factor(s, RewardConstants(gait_error_sigma=0.25))
    assert on_set.tolist() == pytest.approx(np.exp(-4.0 * np.array([0.5, 0.5, 0.25, 0.25, 1.0])))
    tolerant = R.gait_error_factor(s, RewardConstants(gait_error_sigma=0.25, gait_error_form="transition"))
    # the next beat is two feet off the overlap and the flight (in the env the tracker moves on it first)
    assert tolerant.tolist() == pytest.approx(np.exp(-4.0 * np.array([0.0, 0.0, 0.25, 0.25, 0.5])))
    with pytest.raises(ConfigError, match="reward.constants.gait_error_form"):
        RewardConstants(gait_error_form="smooth")


def test_a_delayed_overlap_is_an_error_until_the_desired_set_has_been_held():
    rh, lh = [False, False, False, True], [False, False, True, False]  # a rotary gallop's RH, then LH
    hind_pair = np.array([[False, False, True, True]] * 3)  # LH lands while RH is down: the overlap
    held = np.array([0.02, 0.04, 0.1])  # s in the RH state: LH lands with it, after two steps, later
    s = signals(3, contact=hind_pair, gait_desired=np.array([rh] * 3), gait_next=np.array([lh] * 3),
                gait_live=np.ones(3, dtype=bool), gait_state_time=held)
    at_once = RewardConstants(gait_error_sigma=0.25, gait_error_form="transition")
    assert R.gait_error_factor(s, at_once).tolist() == pytest.approx([1.0, 1.0, 1.0])
    delayed = RewardConstants(gait_error_sigma=0.25, gait_error_form="transition", gait_overlap_after_s=0.04)
    assert R.gait_error_factor(s, delayed).tolist() == pytest.approx([np.exp(-1.0), 1.0, 1.0])
    with pytest.raises(ConfigError, match="reward.constants.gait_overlap_after_s: must be >= 0"):
        RewardConstants(gait_overlap_after_s=-0.1)


def test_stray_touchdown_counts_the_feet_landing_off_both_the_desired_and_the_next_set():
    rh, lh = [False, False, False, True], [False, False, True, False]  # a rotary gallop's RH, then LH
    touchdown = np.array([[False, False, False, True],  # RH lands: its own beat
                          [False, False, True, False],  # LH lands early: the next beat
                          [True, True, False, True],  # both fore feet tap as RH lands: two strays
                          [True, True, False, False],  # the same tap, the tracker parked: still counted
                          [True, True, False, False]])  # the same with no gait: nothing
    gait_set = np.array([True, True, True, True, False])
    s = signals(5, touchdown=touchdown, gait_desired=np.array([rh] * 5), gait_next=np.array([lh] * 5),
                gait_set=gait_set, gait_live=np.array([True, True, True, False, False]))
    assert R.stray_touchdown(s, RewardConstants()).tolist() == [0.0, 0.0, 2.0, 2.0, 0.0]
    assert R.RewardTable(RewardConfig(), DT).compute(s)[1]["stray_touchdown"].tolist() == [0.0] * 5
    on = RewardConfig(scale=0.1)
    on.weights.stray_touchdown = -10.0
    assert R.RewardTable(on, DT).compute(s)[1]["stray_touchdown"].tolist() == pytest.approx([0, 0, -2, -2, 0])
    with pytest.raises(ConfigError, match="reward.weights.stray_touchdown: a cost term's weight must be <= 0"):
        RewardWeights(stray_touchdown=1.0)


def test_swing_height_pays_feet_at_the_desired_sets_reference_height():
    desired = np.array([[True, False, False, True]] * 4)  # LF and RH down, RF and LH in the air
    height = np.array([[0.0, 0.08, 0.08, 0.0],  # the reference: full pay
                       [0.0, 0.0, 0.0, 0.0],  # four feet down: the two swing feet 0.08 m short
                       [0.0, 0.08, 0.08, 0.0],  # the reference, but the tracker is parked
                       [0.0, 0.08, 0.08, 0.0]])  # the reference, but no gait
    live = np.array([True, True, False, False])
    s = signals(4, foot_height=height, gait_desired=desired, gait_live=live)
    k = RewardConstants(swing_height_target=0.08, swing_height_sigma=0.01)
    assert R.swing_height(s, k).tolist() == pytest.approx([1.0, np.exp(-2 * 0.08**2 / 0.01), 0.0, 0.0])
    off = R.RewardTable(RewardConfig(), DT).compute(s)[1]["swing_height"]
    assert off.tolist() == [0.0] * 4  # the paper's weight: out of the sum
    on = RewardConfig(scale=0.1)
    on.weights.swing_height = 2.0
    assert R.RewardTable(on, DT).compute(s)[1]["swing_height"] == pytest.approx(0.2 * R.swing_height(s, k))
    with pytest.raises(ConfigError, match="reward.constants.swing_height_sigma: must be > 0"):
        RewardConstants(swing_height_sigma=0.0)
    with pytest.raises(ConfigError, match="reward.constants.swing_height_target: must be >= 0"):
        RewardConstants(swing_height_target=-0.1)


def test_every_term_is_declared_once_with_a_sign_class_and_its_weight_field():
    import dataclasses

    from gait_sweep.config import ConfigError, RewardWeights

    names = [t.name for t in R.TERMS]
    assert len(set(names)) == len(names) and all(t.kind in (R.REWARD, R.COST) for t in R.TERMS)
    assert all((t.weight >= 0) == (t.kind == R.REWARD) or t.weight == 0 for t in R.TERMS)
    fields = dataclasses.fields(RewardWeights)
    assert [f.name for f in fields] == names and [f.default for f in fields] == [t.weight for t in R.TERMS]
    with pytest.raises(ConfigError, match="reward.weights.joint_torque: a cost term's weight must be <= 0"):
        RewardWeights(joint_torque=1.0)
    with pytest.raises(ConfigError, match="reward.weights.gait: a reward term's weight must be >= 0"):
        RewardWeights(gait=-1.0)
    with pytest.raises(ConfigError, match="reward.weights.lin_vel: must be a finite number"):
        RewardWeights(lin_vel=float("inf"))


def test_dt_is_applied_once_to_the_constants_that_carry_it():
    k = RewardConstants()
    step = R.per_step(k, 0.5)
    for f in dataclasses_fields(k):
        expected = getattr(k, f) * 0.5 if f in k.PER_DT else getattr(k, f)
        assert getattr(step, f) == expected, f
    assert "c_v2" not in k.PER_DT  # eq. 5's error scale has its own dt switch (v_scale_dt)


def dataclasses_fields(obj) -> list[str]:
    import dataclasses

    return [f.name for f in dataclasses.fields(obj)]


def test_squared_norm_is_bitwise_numpys_sum_and_norm():
    """The short-axis |v|^2 the reward terms use gives numpy's own results to the last bit, so
    swapping it in changed no reward (np.sum and np.linalg.norm add a short axis in index order too)."""
    from gait_sweep.mdp.geometry import squared_norm

    rng = np.random.default_rng(0)
    for shape in ((1024, 3), (1024, 4, 3), (1024, 4, 2), (7, 2)):
        v = rng.normal(size=shape) * 10.0 ** rng.integers(-3, 3, size=shape)
        assert np.array_equal(squared_norm(v), np.sum(v**2, axis=-1))
        assert np.array_equal(np.sqrt(squared_norm(v)), np.linalg.norm(v, axis=-1))
