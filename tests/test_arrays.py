"""The env's stages on both kinds of array (gait_sweep.sim.arrays): the same inputs as numpy arrays and as
torch tensors give the same outputs, of the input's kind. The warp backend's env runs them on torch;
the mujoco backend's on numpy."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from gait_sweep.config import CONF_DIR, GaitConfig, RewardConstants, load_gait
from gait_sweep.mdp import geometry, rewards
from gait_sweep.mdp.constraints import ABORTS, AbortState, evaluate_aborts
from gait_sweep.mdp.energy import actuator_energies
from gait_sweep.sim.arrays import Arrays
from gait_sweep.sim.gaits import GaitTracker

N = 64
DT = 0.02
TORCH = Arrays.torch_on("cpu")


def _to_torch(x):
    return torch.from_numpy(x) if isinstance(x, np.ndarray) else x


def _same(a, b, tol: float = 1e-12) -> None:
    assert isinstance(b, torch.Tensor), type(b)
    np.testing.assert_allclose(np.asarray(a, dtype=float), b.numpy().astype(float), rtol=0, atol=tol)


def random_signals(rng: np.random.Generator) -> rewards.Signals:
    u = lambda *shape: rng.normal(size=shape)  # noqa: E731
    b = lambda *shape: rng.random(shape) < 0.5  # noqa: E731
    contact = b(N, 4)
    return rewards.Signals(
        dt=DT, base_lin_vel=u(N, 3), lin_vel_cmd=u(N, 3), base_ang_vel=u(N, 3), ang_vel_cmd=u(N, 3),
        joint_torque=20 * u(N, 12), prev_joint_torque=20 * u(N, 12), joint_vel=u(N, 12), prev_joint_vel=u(N, 12),
        foot_height=0.1 * rng.random((N, 4)), foot_vel=u(N, 4, 3), contact=contact, touchdown=b(N, 4),
        air_time=2.0 * rng.random((N, 4)), roll=0.2 * u(N), pitch=0.2 * u(N), base_height=0.5 + 0.1 * u(N),
        base_height_target=0.56, base_vz=u(N), prev_base_vz=u(N), gait_live=b(N),
        gait_desired=np.where(b(N, 1), contact, b(N, 4)),  # half the envs on their desired set
        gait_next=b(N, 4),
        gait_set=b(N), gait_state_time=0.08 * rng.random(N),
    )


def torch_signals(s: rewards.Signals) -> rewards.Signals:
    return dataclasses.replace(s, **{f.name: _to_torch(getattr(s, f.name)) for f in dataclasses.fields(s)})


@pytest.mark.parametrize("constants", [
    {}, {"foot_clearance_form": "product", "gait_form": "per_foot", "gait_gate": "tracking", "only_positive": True},
    {"gait_form": "signed", "v_scale_dt": False}, {"gait_gate": "linear", "gait_gate_floor": 0.2},
    {"gait_form": "per_foot", "gait_error_sigma": 0.25},
    {"gait_error_sigma": 0.25, "gait_error_form": "transition"},
    {"gait_error_sigma": 0.25, "gait_error_form": "transition", "gait_overlap_after_s": 0.04},
])
def test_every_reward_term_and_the_table_agree_on_both_kinds(constants):
    from gait_sweep.config import RewardConfig

    cfg = RewardConfig(constants=RewardConstants(**constants))
    table = rewards.RewardTable(cfg, DT)
    s = random_signals(np.random.default_rng(0))
    total, terms = table.compute(s)
    total_t, terms_t = table.compute(torch_signals(s))
    _same(total, total_t)
    assert terms.keys() == terms_t.keys() and len(terms) == len(rewards.TERMS)
    for name in terms:
        _same(terms[name], terms_t[name])
    weighted = [name for name, w in ((t.name, getattr(cfg.weights, t.name)) for t in rewards.TERMS) if w]
    assert all(np.count_nonzero(terms[name]) > N // 8 for name in weighted)  # the inputs exercise every term


def test_aborts_energy_and_geometry_agree_on_both_kinds():
    rng = np.random.default_rng(1)
    state = AbortState(non_foot_contact=rng.random(N) < 0.2, base_height=0.5 + 0.2 * rng.normal(size=N),
                       base_height_init=0.56, base_xy=0.2 * rng.normal(size=(N, 2)), yaw=rng.normal(size=N))
    state_t = dataclasses.replace(state, **{k: _to_torch(getattr(state, k)) for k in ("non_foot_contact",
                                  "base_height", "base_xy", "yaw")})

    class Every:
        aborts = list(ABORTS)
        height_below, height_above, corridor_x_min, corridor_y_max = 0.2, 0.1, -0.3, 0.1

    hits, hits_t = evaluate_aborts(Every, state), evaluate_aborts(Every, state_t)
    for name in ABORTS:
        assert hits_t[name].dtype == torch.bool and hits[name].tolist() == hits_t[name].tolist(), name
        assert 0 < hits[name].sum() < N, name  # each abort fires for some envs and not others

    tau, dq = 30 * rng.normal(size=(N, 2, 12)), 0.01 * rng.normal(size=(N, 2, 12))
    _same(actuator_energies(tau, dq), actuator_energies(torch.from_numpy(tau), torch.from_numpy(dq)))

    q = rng.normal(size=(N, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    v = rng.normal(size=(N, 3))
    qt, vt = torch.from_numpy(q), torch.from_numpy(v)
    _same(geometry.quat_rotate_inverse(q, v), geometry.quat_rotate_inverse(qt, vt))
    _same(geometry.yaw_sin_cos(q), geometry.yaw_sin_cos(qt))
    for a, b in zip(geometry.quat_to_rpy(q), geometry.quat_to_rpy(qt)):
        _same(a, b)


@pytest.mark.parametrize("gait", [
    load_gait(CONF_DIR / "gait" / "rotary_gallop.yaml"),
    dataclasses.replace(load_gait(CONF_DIR / "gait" / "pace.yaml"), mode="clocked", period_s=0.4),
    GaitConfig(name="set", gaits=["trot", "half_bound", "none"], adaptive={"goal": 0.8, "rate": 0.5},
               members=[load_gait(CONF_DIR / "gait" / f"{g}.yaml") for g in ("trot", "half_bound", "none")]),
], ids=["rotary_gallop", "pace_clocked", "adaptive_set"])
def test_the_gait_tracker_runs_the_same_on_both_kinds(gait):
    """Random contact sets, resets and a set's draws: every step's match, live flag, desired set and
    observation agree, and a set's adaptive running match too."""
    host = GaitTracker(gait, N, DT, rng=np.random.default_rng(3))
    dev = GaitTracker(gait, N, DT, rng=np.random.default_rng(3), arrays=TORCH)
    rng = np.random.default_rng(4)
    host.reset(np.arange(N))
    dev.reset(torch.arange(N))
    matched = 0
    for step in range(200):
        # mostly the desired set or the next one (so trackers advance), sometimes noise
        desired = host.desired()
        contact = np.where(rng.random((N, 1)) < 0.7, host.table[host.member, (host.index + 1) % np.maximum(
            host.lengths[host.member], 1)], rng.random((N, 4)) < 0.5)
        contact = np.where(rng.random((N, 1)) < 0.2, desired, contact)
        m, live = host.update(contact)
        mt, live_t = dev.update(torch.from_numpy(contact))
        assert m.tolist() == mt.tolist() and live.tolist() == live_t.tolist(), step
        assert host.desired().tolist() == dev.desired().tolist()
        _same(host.observation(), dev.observation())
        matched += int(m.sum())
        if step % 37 == 36:
            ids = np.flatnonzero(rng.random(N) < 0.3)
            host.reset(ids)
            dev.reset(torch.from_numpy(ids))
    assert matched > N  # the trackers advanced and matched
    np.testing.assert_array_equal(host.running_match, dev.running_match)
    assert host.member.tolist() == dev.member.tolist()


def test_actuation_holds_its_constants_in_the_actions_kind(compose):
    from gait_sweep.sim.actuation import Actuation
    from gait_sweep.sim.robot import build_model

    for control in (["control=pd"], ["control=torque", "control.feedforward=stance"]):
        cfg = compose(control)
        model = build_model(cfg.robot, cfg.control, cfg.env)
        host, dev = Actuation(model, cfg), Actuation(model, cfg, arrays=TORCH)
        a = np.random.default_rng(5).normal(size=(N, 12))
        _same(host.ctrl(a), dev.ctrl(torch.from_numpy(a)))
