"""The ANYmal C MuJoCo model, built with MjSpec from the robot config's numbers.

Every body frame keeps the base frame's orientation (the YAML gives anchors, axes and inertias in base
axes at zero joint angles), so a child body sits at its anchor minus its parent's anchor and each
inertia tensor is used as given. Only robot-vs-floor contacts are generated (no self-collision): the
feet for locomotion, the other links to detect a wrong contact (eq. 16).

Sensors are laid out so that one mujoco.rollout call returns, per physics step, everything the
observations, rewards and the energy estimate need; `SensorLayout` names their slices.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gait_sweep.config import JOINTS, LEGS, ControlConfig, EnvConfig, RobotConfig, joint_names

# the physics state a rollout carries between policy steps (mujoco.rollout, mj_getState / mj_setState)
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
FLOOR = "floor"
BASE = "base"
IMU_SITE = "imu"
LINKS = ("HIP", "THIGH", "SHANK")


def foot_name(leg: str) -> str:
    return f"{leg}_FOOT"


def _inertia(i) -> list[float]:
    return [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz]


def stance_qpos(robot: RobotConfig) -> np.ndarray:
    """Generalised coordinates of the nominal stance: base at base_height, upright, legs in the pose."""
    pose = robot.standing_pose
    joints = np.concatenate([getattr(pose, leg) for leg in LEGS])
    return np.concatenate([[0.0, 0.0, pose.base_height, 1.0, 0.0, 0.0, 0.0], joints])


def _add_actuators(spec: mujoco.MjSpec, robot: RobotConfig, control: ControlConfig) -> None:
    limit = robot.actuators.peak_torque
    for name in joint_names():
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-limit, limit]
        if control.mode == "torque" and control.prior.enabled:
            # force = ctrl + biasprm[1] q + biasprm[2] qdot: Actuation.set_prior_weight sets the PD prior's
            # gains in biasprm (zero: pure torque) and adds its constant part to ctrl; the force range
            # clips the sum at the peak torque
            act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            act.biasprm[:3] = [0.0, 0.0, 0.0]
        elif control.mode == "torque":
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [-limit, limit]
        else:  # PD evaluated by MuJoCo each physics step: force = kp * ctrl - kp * q - kd * qdot
            act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            act.gainprm[0] = control.kp
            act.biasprm[:3] = [0.0, -control.kp, -control.kd]


def _add_leg(spec: mujoco.MjSpec, base: mujoco.MjsBody, robot: RobotConfig, leg: str) -> None:
    cfg = robot.legs[leg]
    col = robot.collision
    parent, parent_origin = base, np.zeros(3)
    for joint_key, link in zip(JOINTS, LINKS):
        j = getattr(cfg, joint_key)
        origin = np.asarray(j.anchor, dtype=float)
        body = parent.add_body(name=f"{leg}_{link}", pos=origin - parent_origin)
        body.mass = j.link_mass
        body.ipos = np.asarray(j.link_com) - origin
        body.fullinertia = _inertia(j.link_inertia)
        body.explicitinertial = True
        jnt = body.add_joint(name=f"{leg}_{joint_key}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=j.axis)
        jnt.damping = [robot.actuators.joint_damping, 0.0, 0.0]  # MuJoCo 4: polynomial coefficients
        if j.range is not None:
            jnt.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            jnt.range = j.range
        if link == "HIP":
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[col.hip_radius, 0, 0],
                                 pos=np.asarray(j.link_com) - origin)
        else:
            child = np.asarray(cfg.KFE.anchor if link == "THIGH" else cfg.foot_centre) - origin
            end = child if link == "THIGH" else col.shank_fraction * child
            radius = col.thigh_radius if link == "THIGH" else col.shank_radius
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, *end], size=[radius, 0, 0])
        geom.name = f"{leg}_{link}"
        geom.mass = 0.0  # link mass is the explicit inertial above
        parent, parent_origin = body, origin
    foot = np.asarray(cfg.foot_centre) - parent_origin
    g = parent.add_geom(name=foot_name(leg), type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=foot,
                        size=[robot.foot.radius, 0, 0])
    g.friction = [robot.foot.friction, 0.005, 0.0001]
    g.mass = 0.0
    parent.add_site(name=foot_name(leg), pos=foot)


def _set_contact_and_solver(spec: mujoco.MjSpec, env: EnvConfig) -> None:
    opt = spec.option
    opt.timestep = env.timestep
    opt.cone = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC,
                "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}[env.contact.cone]
    opt.impratio = env.contact.impratio
    opt.noslip_iterations = env.contact.noslip_iterations
    opt.solver = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG,
                  "pgs": mujoco.mjtSolver.mjSOL_PGS}[env.solver.solver]
    opt.iterations = env.solver.iterations
    opt.ls_iterations = env.solver.ls_iterations
    opt.tolerance = env.solver.tolerance
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST  # stable with joint damping at 200 Hz
    # Contacts are explicit floor pairs (the robot never collides with itself): MuJoCo then skips
    # its broad phase, a tenth of a physics step here.
    for g in spec.geoms:
        g.contype, g.conaffinity = 0, 0
        if g.name == FLOOR:
            continue
        pair = spec.add_pair(geomname1=FLOOR, geomname2=g.name)
        pair.condim = env.contact.condim
        pair.solref = env.contact.solref
        pair.solimp = env.contact.solimp
        pair.friction = [g.friction[0], g.friction[0], g.friction[1], g.friction[2], g.friction[2]]


def _add_sensor(spec, name, stype, objtype, objname, reftype=None, refname="", intprm=None):
    s = spec.add_sensor(name=name, type=stype, objtype=objtype, objname=objname)
    if reftype is not None:
        s.reftype, s.refname = reftype, refname
    if intprm is not None:
        s.intprm[: len(intprm)] = intprm
    return s


def _add_sensors(spec: mujoco.MjSpec) -> None:
    S, Obj = mujoco.mjtSensor, mujoco.mjtObj
    site = Obj.mjOBJ_SITE
    _add_sensor(spec, "base_pos", S.mjSENS_FRAMEPOS, site, IMU_SITE)
    _add_sensor(spec, "base_quat", S.mjSENS_FRAMEQUAT, site, IMU_SITE)
    _add_sensor(spec, "base_linvel", S.mjSENS_VELOCIMETER, site, IMU_SITE)  # base frame (state estimator)
    _add_sensor(spec, "base_linvel_world", S.mjSENS_FRAMELINVEL, site, IMU_SITE)
    _add_sensor(spec, "base_gyro", S.mjSENS_GYRO, site, IMU_SITE)
    _add_sensor(spec, "base_acc", S.mjSENS_ACCELEROMETER, site, IMU_SITE)
    for name in joint_names():
        _add_sensor(spec, f"{name}_pos", S.mjSENS_JOINTPOS, Obj.mjOBJ_JOINT, name)
    for name in joint_names():
        _add_sensor(spec, f"{name}_vel", S.mjSENS_JOINTVEL, Obj.mjOBJ_JOINT, name)
    for name in joint_names():
        _add_sensor(spec, f"{name}_torque", S.mjSENS_ACTUATORFRC, Obj.mjOBJ_ACTUATOR, name)
    for leg in LEGS:
        _add_sensor(spec, f"{leg}_foot_pos", S.mjSENS_FRAMEPOS, site, foot_name(leg))
    for leg in LEGS:
        _add_sensor(spec, f"{leg}_foot_vel", S.mjSENS_FRAMELINVEL, site, foot_name(leg))
    # contact sensor intprm: data spec bits (1 found, 2 force), reduce (3 = net force), num
    for leg in LEGS:
        _add_sensor(spec, f"{leg}_foot_contact", S.mjSENS_CONTACT, Obj.mjOBJ_GEOM, foot_name(leg),
                    Obj.mjOBJ_GEOM, FLOOR, intprm=[3, 3, 1])
    # one sensor counts every floor contact; those beyond the feet' are wrong contacts (eq. 16)
    _add_sensor(spec, "floor_contacts", S.mjSENS_CONTACT, Obj.mjOBJ_GEOM, FLOOR, intprm=[1, 0, 1])


def build_spec(robot: RobotConfig, control: ControlConfig, env: EnvConfig) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = "anymal_c"
    spec.compiler.degree = False  # joint ranges in the YAML are radians
    floor = spec.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05])
    floor.friction = [robot.foot.friction, 0.005, 0.0001]
    spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1])

    base = spec.worldbody.add_body(name=BASE, pos=[0, 0, robot.standing_pose.base_height])
    base.add_freejoint(name="root")
    base.mass = robot.base.mass
    base.ipos = robot.base.com
    base.fullinertia = _inertia(robot.base.inertia)
    base.explicitinertial = True
    half = robot.collision.base_length / 2
    bg = base.add_geom(name=BASE, type=mujoco.mjtGeom.mjGEOM_CYLINDER, fromto=[-half, 0, 0, half, 0, 0],
                       size=[robot.collision.base_radius, 0, 0])
    bg.mass = 0.0
    base.add_site(name=IMU_SITE)
    for leg in LEGS:
        _add_leg(spec, base, robot, leg)
    _add_actuators(spec, robot, control)
    _add_sensors(spec)
    _set_contact_and_solver(spec, env)
    spec.add_key(name="stance", qpos=stance_qpos(robot))
    return spec


def build_model(robot: RobotConfig, control: ControlConfig, env: EnvConfig) -> mujoco.MjModel:
    return build_spec(robot, control, env).compile()


@dataclass(frozen=True)
class SensorLayout:
    """Column slices of mujoco's sensordata for each signal the env reads (batched over leading dims)."""

    base_pos: slice
    base_quat: slice
    base_linvel: slice
    base_linvel_world: slice
    base_gyro: slice
    base_acc: slice
    joint_pos: slice
    joint_vel: slice
    joint_torque: slice
    foot_pos: slice  # 4 x 3, LEGS order
    foot_vel: slice  # 4 x 3
    foot_contact: slice  # 4 x (found, fx, fy, fz)
    floor_contacts: slice  # number of contacts of anything with the floor

    @staticmethod
    def of(model: mujoco.MjModel) -> "SensorLayout":
        def span(first: str, last: str) -> slice:
            a = model.sensor(first).id
            b = model.sensor(last).id
            start = int(model.sensor_adr[a])
            stop = int(model.sensor_adr[b] + model.sensor_dim[b])
            return slice(start, stop)

        one = lambda n: span(n, n)  # noqa: E731
        j0, j1 = joint_names()[0], joint_names()[-1]
        l0, l1 = LEGS[0], LEGS[-1]
        return SensorLayout(
            base_pos=one("base_pos"), base_quat=one("base_quat"), base_linvel=one("base_linvel"),
            base_linvel_world=one("base_linvel_world"), base_gyro=one("base_gyro"), base_acc=one("base_acc"),
            joint_pos=span(f"{j0}_pos", f"{j1}_pos"), joint_vel=span(f"{j0}_vel", f"{j1}_vel"),
            joint_torque=span(f"{j0}_torque", f"{j1}_torque"),
            foot_pos=span(f"{l0}_foot_pos", f"{l1}_foot_pos"), foot_vel=span(f"{l0}_foot_vel", f"{l1}_foot_vel"),
            foot_contact=span(f"{l0}_foot_contact", f"{l1}_foot_contact"),
            floor_contacts=one("floor_contacts"),
        )


def stance_torques(robot: RobotConfig, env: EnvConfig, settle_s: float = 2.0) -> np.ndarray:
    """The 12 joint torques that hold the standing pose: a PD stand at the stance targets (kp 80,
    kd 2) simulated for settle_s, its last actuator forces (LF RF LH RH x HAA HFE KFE)."""
    from gait_sweep.config import ControlConfig

    m = build_model(robot, ControlConfig(mode="pd"), env)
    d = mujoco.MjData(m)
    d.qpos[:] = stance_qpos(robot)
    d.ctrl[:] = d.qpos[7:]
    for _ in range(int(round(settle_s / m.opt.timestep))):
        mujoco.mj_step(m, d)
    return d.actuator_force.copy()


def hip_height(robot: RobotConfig, env: EnvConfig) -> float:
    """Height of the hip flexion (HFE) axes above the floor in the nominal stance, averaged over the
    legs: the h of the Froude number v^2 / (g h) that compares gaits across animal sizes."""
    from gait_sweep.config import ControlConfig

    m = build_model(robot, ControlConfig(mode="pd"), env)
    d = mujoco.MjData(m)
    d.qpos[:] = stance_qpos(robot)
    mujoco.mj_kinematics(m, d)
    return float(np.mean([d.xpos[m.body(f"{leg}_THIGH").id][2] for leg in LEGS]))
