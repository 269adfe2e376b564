"""Eq. 21-23: the actuator energy estimate and the Cost of Transport, by hand and through MuJoCo."""

import numpy as np
import pytest
import torch

from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, actuator_energies, actuator_energy, cost_of_transport, logged_energy


def test_constant_torque_over_known_displacement():
    # 5 N m on one joint while it turns 0.3 rad in 30 uneven steps: 1.5 J under every definition
    dq = np.zeros((30, 12))
    dq[:, 4] = np.random.default_rng(0).dirichlet(np.ones(30)) * 0.3
    tau = np.zeros((30, 12))
    tau[:, 4] = 5.0
    for d in ENERGY_DEFINITIONS:
        assert actuator_energy(tau, dq, d).sum() == pytest.approx(1.5, rel=1e-12)
    # braking: the same torque against the motion is -1.5 J signed, free when only positive work counts
    assert actuator_energy(tau, -dq, "signed").sum() == pytest.approx(-1.5, rel=1e-12)
    assert actuator_energy(tau, -dq, "positive").sum() == 0.0
    assert actuator_energy(tau, -dq, "absolute").sum() == pytest.approx(1.5, rel=1e-12)


def test_passive_swing_signed_work_is_near_zero():
    # a joint swinging on a spring, tau = -k q, q = A sin(w t), over whole periods: the spring takes back
    # all it gave, so the signed estimate vanishes while positive and absolute work do not
    k, amp, w, dt = 40.0, 0.4, 2 * np.pi * 1.5, 1e-4
    t = np.arange(0.0, 2.0 + dt / 2, dt)  # 3 periods
    q = amp * np.sin(w * t)
    tau = -k * q[:-1]  # torque applied during each step, from the state at its start
    e = actuator_energies(tau[:, None], np.diff(q)[:, None]).sum(axis=0)
    signed, positive, absolute = e
    per_quarter = 0.5 * k * amp**2  # energy stored in the spring at full swing
    assert abs(signed) < 1e-3 * absolute
    assert absolute == pytest.approx(12 * per_quarter, rel=1e-3)  # 4 quarter swings per period
    assert positive == pytest.approx(absolute / 2, rel=1e-3)


def test_unknown_energy_definition_is_refused():
    with pytest.raises(ValueError, match="energy definition"):
        actuator_energy(np.zeros(3), np.zeros(3), "electrical")


def test_cost_of_transport_of_a_known_trajectory():
    # 44.97 kg robot, 10 m in a straight line for 2000 J: CoT = 2000 / (44.97 * 9.81 * 10)
    assert cost_of_transport(2000.0, 44.97, 10.0) == pytest.approx(2000.0 / (44.97 * 9.81 * 10.0), rel=1e-12)
    assert cost_of_transport(2000.0, 44.97, 0.0) is None  # "not defined", not inf
    assert cost_of_transport(2000.0, 44.97, 0.01) is None
    assert cost_of_transport(2000.0, 44.97, float("nan")) is None


def test_logged_energy_matches_the_stepwise_sum():
    rng = np.random.default_rng(1)
    q0 = rng.normal(size=12)
    q = q0 + np.cumsum(rng.normal(scale=0.01, size=(50, 12)), axis=0)
    tau = rng.normal(scale=20, size=(50, 12))
    dq = np.diff(np.vstack([q0, q]), axis=0)
    for d in ENERGY_DEFINITIONS:
        assert logged_energy(q0, tau, q, d) == pytest.approx(actuator_energy(tau, dq, d).sum(), rel=1e-12)


def test_env_accumulates_eq23_at_physics_rate(compose):
    """Torque mode, a constant torque on one knee only: the env's signed energy equals that torque
    times the knee's displacement, and positive/absolute follow its sign, to rounding."""
    from gait_sweep.sim.env import GaitEnv

    cfg = compose(["control=torque", "env.nthread=1"])
    env = GaitEnv(cfg, 2)
    knee = 2  # LF_KFE
    a = torch.zeros(2, 12)
    a[0, knee], a[1, knee] = 0.5, -0.5
    tau = cfg.control.action_scale * 0.5
    q0 = env.qpos[:, 7 + knee].copy()
    for _ in range(3):
        env.step(a)
    assert (env.episode_length_buf.numpy() == 3).all()  # no reset in between
    dq = env.qpos[:, 7 + knee] - q0
    signed, positive, absolute = env.energy.T
    expect = np.array([tau, -tau]) * dq
    np.testing.assert_allclose(signed, expect, rtol=1e-9, atol=1e-12)
    assert np.all(absolute >= np.abs(signed) - 1e-12) and np.all(positive >= signed - 1e-12)
    env.close()
