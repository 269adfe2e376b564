from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gait_sweep.config import LEGS
from gait_sweep.sim.robot import SensorLayout, build_model, stance_qpos


@pytest.fixture(scope="module")
def pd_model(request):
    from gait_sweep.config import compose_config

    cfg = compose_config(["control=pd"])
    return cfg, build_model(cfg.robot, cfg.control, cfg.env)


def test_total_mass(pd_model):
    cfg, m = pd_model
    assert sum(m.body_mass) == pytest.approx(44.97, abs=0.005)
    assert sum(m.body_mass) == pytest.approx(cfg.robot.total_mass, rel=1e-4)


def test_feet_at_zero_angles_match_yaml(pd_model):
    cfg, m = pd_model
    d = mujoco.MjData(m)
    d.qpos[:] = 0.0
    d.qpos[3] = 1.0  # base at the origin, upright, all joint angles zero
    mujoco.mj_kinematics(m, d)
    for leg in LEGS:
        np.testing.assert_allclose(d.site(f"{leg}_FOOT").xpos, cfg.robot.legs[leg].foot_centre, atol=1e-9)


def test_feet_in_stance_pose(pd_model):
    cfg, m = pd_model
    d = mujoco.MjData(m)
    d.qpos[:] = stance_qpos(cfg.robot)
    mujoco.mj_kinematics(m, d)
    feet = np.array([d.site(f"{leg}_FOOT").xpos for leg in LEGS])
    # the YAML: "foot sphere centres then sit about 0.031 m above the floor"
    np.testing.assert_allclose(feet[:, 2], 0.031, atol=0.002)
    # symmetric stance: left/right mirror in y, fore/hind mirror in x
    np.testing.assert_allclose(feet[0, :2], [-feet[2, 0], feet[2, 1]], atol=1e-6)
    np.testing.assert_allclose(feet[0, :2], [feet[1, 0], -feet[1, 1]], atol=1e-6)
    # hand computation for LF: HFE and KFE rotate the shank-foot chain about y in the sagittal plane
    leg = cfg.robot.legs["LF"]
    hfe, kfe = cfg.robot.standing_pose.LF[1], cfg.robot.standing_pose.LF[2]

    def rot_y(a, v):
        return np.array([np.cos(a) * v[0] + np.sin(a) * v[2], v[1], -np.sin(a) * v[0] + np.cos(a) * v[2]])

    thigh = np.subtract(leg.KFE.anchor, leg.HFE.anchor)
    shank = np.subtract(leg.foot_centre, leg.KFE.anchor)
    expected = np.add(leg.HFE.anchor, rot_y(hfe, thigh + rot_y(kfe, shank)))
    expected[2] += cfg.robot.standing_pose.base_height
    np.testing.assert_allclose(feet[0], expected, atol=1e-9)


def test_only_floor_contacts_and_sensor_layout(pd_model):
    _, m = pd_model
    assert all(m.geom_contype == 0) and all(m.geom_conaffinity == 0)  # explicit floor pairs only
    assert m.npair == m.ngeom - 1
    L = SensorLayout.of(m)
    assert L.joint_pos.stop - L.joint_pos.start == 12
    assert L.foot_contact.stop - L.foot_contact.start == 16
    assert L.floor_contacts.stop - L.floor_contacts.start == 1


def test_stand_10s_holds(pd_model):
    """Under joint PD at the stance targets, a 10 s stand neither sinks nor slides (> 2 cm)."""
    cfg, m = pd_model
    L = SensorLayout.of(m)
    d = mujoco.MjData(m)
    d.qpos[:] = stance_qpos(cfg.robot)
    d.ctrl[:] = d.qpos[7:]
    settle = int(0.5 / m.opt.timestep)
    for _ in range(settle):  # the feet drop the keyframe's 1 mm and the PD sags to its static error
        mujoco.mj_step(m, d)
    z0, feet0 = d.qpos[2], d.sensordata[L.foot_pos].reshape(4, 3).copy()
    assert z0 > 0.5
    for _ in range(int(10.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    feet = d.sensordata[L.foot_pos].reshape(4, 3)
    assert z0 - d.qpos[2] < 0.02
    assert np.linalg.norm((feet - feet0)[:, :2], axis=1).max() < 0.02
    assert np.all(d.sensordata[L.foot_contact].reshape(4, 4)[:, 0] > 0)
