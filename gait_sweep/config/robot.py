"""Schemas of the robot group (conf/robot/*.yaml): links, joints, feet, actuators, stance."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
from omegaconf import MISSING

from gait_sweep.config.checks import ConfigError, finite_tree, positive, vector

LEGS = ("LF", "RF", "LH", "RH")
DIAGRAM_LEGS = ("LH", "RH", "LF", "RF")  # every footfall diagram's rows, top to bottom (the paper's Figure 2)
JOINTS = ("HAA", "HFE", "KFE")


def joint_names() -> list[str]:
    """The model's 12 joint names, LEGS x JOINTS in that order (LF_HAA, LF_HFE, ... RH_KFE)."""
    return [f"{leg}_{j}" for leg in LEGS for j in JOINTS]


@dataclass
class InertiaConfig:
    """Inertia tensor about the link's centre of mass, in base-frame axes (kg m^2)."""

    ixx: float = MISSING
    iyy: float = MISSING
    izz: float = MISSING
    ixy: float = MISSING
    ixz: float = MISSING
    iyz: float = MISSING


@dataclass
class JointConfig:
    """One leg joint and the link it drives, all in the base frame at zero joint angles."""

    anchor: List[float] = MISSING
    axis: List[float] = MISSING
    range: Optional[List[float]] = None  # None: unlimited
    link_mass: float = MISSING
    link_com: List[float] = MISSING
    link_inertia: InertiaConfig = MISSING


@dataclass
class LegConfig:
    HAA: JointConfig = MISSING
    HFE: JointConfig = MISSING
    KFE: JointConfig = MISSING
    foot_centre: List[float] = MISSING


@dataclass
class BaseLinkConfig:
    mass: float = MISSING
    com: List[float] = MISSING
    inertia: InertiaConfig = MISSING
    collision_hint: str = ""


@dataclass
class FootConfig:
    radius: float = MISSING
    friction: float = MISSING


@dataclass
class ActuatorConfig:
    peak_torque: float = MISSING  # N m
    max_velocity: float = MISSING  # rad/s
    joint_damping: float = MISSING  # N m s / rad, passive


@dataclass
class StandingPoseConfig:
    """Joint angles (HAA, HFE, KFE) per leg and the base height with the feet on the ground."""

    LF: List[float] = MISSING
    RF: List[float] = MISSING
    LH: List[float] = MISSING
    RH: List[float] = MISSING
    base_height: float = MISSING


@dataclass
class CollisionConfig:
    """Collision shapes of the non-foot links: a modelling choice, used to detect wrong contacts."""

    base_radius: float = 0.1  # cylinder along x (the URDF's collision shape)
    base_length: float = 0.75
    hip_radius: float = 0.07  # sphere at the hip link's centre of mass
    thigh_radius: float = 0.04  # capsule from HFE to KFE
    shank_radius: float = 0.03  # capsule from KFE towards the foot...
    shank_fraction: float = 0.6  # ...covering this fraction of the way, so a planted foot never trips it


def inertia(where: str, i: InertiaConfig) -> None:
    """A physical inertia tensor: positive principal moments that obey the triangle inequality."""
    tensor = np.array([[i.ixx, i.ixy, i.ixz], [i.ixy, i.iyy, i.iyz], [i.ixz, i.iyz, i.izz]])
    moments = np.linalg.eigvalsh(tensor)
    if moments.min() <= 0:
        raise ConfigError(f"{where}: not positive definite (principal moments {np.round(moments, 9).tolist()})")
    a, b, c = moments
    if a + b < c * (1 - 1e-9):
        raise ConfigError(f"{where}: principal moments {np.round(moments, 9).tolist()} violate the triangle "
                          f"inequality (the two smaller must add up to at least the largest)")


@dataclass
class RobotConfig:
    """The robot's physical numbers (conf/robot/*.yaml; ANYmal C: ANYbotics' URDF as lumped by MuJoCo Menagerie)."""

    total_mass: float = MISSING
    base: BaseLinkConfig = MISSING
    legs: Dict[str, LegConfig] = MISSING
    foot: FootConfig = MISSING
    actuators: ActuatorConfig = MISSING
    standing_pose: StandingPoseConfig = MISSING
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    notes: List[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        finite_tree("robot", self)
        positive("robot", self, "total_mass")
        positive("robot.base", self.base, "mass")
        inertia("robot.base.inertia", self.base.inertia)
        if sorted(self.legs) != sorted(LEGS):
            raise ConfigError(f"robot.legs: expected legs {list(LEGS)}, got {sorted(self.legs)}")
        vector("robot.base.com", self.base.com, 3)
        for leg_name, leg in self.legs.items():
            vector(f"robot.legs.{leg_name}.foot_centre", leg.foot_centre, 3)
            for j in JOINTS:
                joint: JointConfig = getattr(leg, j)
                for vec in ("anchor", "axis", "link_com"):
                    vector(f"robot.legs.{leg_name}.{j}.{vec}", getattr(joint, vec), 3)
                if joint.range is not None:
                    vector(f"robot.legs.{leg_name}.{j}.range", joint.range, 2)
                positive(f"robot.legs.{leg_name}.{j}", joint, "link_mass")
                inertia(f"robot.legs.{leg_name}.{j}.link_inertia", joint.link_inertia)
            vector(f"robot.standing_pose.{leg_name}", getattr(self.standing_pose, leg_name), 3)
        parts = self.base.mass + sum(getattr(leg, j).link_mass for leg in self.legs.values() for j in JOINTS)
        if abs(parts - self.total_mass) > 1e-3 * self.total_mass:
            raise ConfigError(f"robot.total_mass: {self.total_mass} kg, but the base and links add up to {parts:.4f} kg")
