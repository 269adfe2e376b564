"""Typed schemas for every Hydra config group, and loading them.

Each group file under conf/ is merged into one of these dataclasses at compose time, so a misspelled
key or a value of the wrong type fails before anything runs, with Hydra naming the key. Fields whose
value must come from the YAML (the robot's numbers) are MISSING in the schema; `validate` turns a
missing or malformed one into an error that names the group file and the field.

One module per stage of the pipeline: robot, environment, control, reward (and constraints), gait,
learning (ppo, train, eval); composed holds the whole run's Config and the loaders; checks the
error type and the value checks they share.
"""

from gait_sweep.config.checks import ConfigError
from gait_sweep.config.composed import (
    CONF_DIR,
    GROUPS,
    STUDIES_CONF_DIR,
    STUDIES_SEARCHPATH,
    Config,
    compose_config,
    config_json,
    discover_gaits,
    eval_decimation,
    load_gait,
    load_group_file,
    load_robot,
    register_schemas,
    validate,
    with_former_defaults,
)
from gait_sweep.config.control import ControlConfig, PriorConfig, TorqueLimitConfig
from gait_sweep.config.environment import CommandConfig, ContactConfig, CurriculumConfig, EnvConfig, SolverConfig
from gait_sweep.config.gait import GaitConfig
from gait_sweep.config.learning import DistillConfig, EvalConfig, PPOConfig, SelectConfig, TrainConfig
from gait_sweep.config.reward import ABORT_NAMES, ConstraintsConfig, RewardConfig, RewardConstants, RewardWeights
from gait_sweep.config.robot import DIAGRAM_LEGS, JOINTS, LEGS, RobotConfig, joint_names

__all__ = [
    "ABORT_NAMES", "CONF_DIR", "DIAGRAM_LEGS", "GROUPS", "JOINTS", "LEGS", "STUDIES_CONF_DIR", "STUDIES_SEARCHPATH",
    "CommandConfig", "Config", "ConfigError", "ConstraintsConfig", "ContactConfig", "ControlConfig",
    "CurriculumConfig", "DistillConfig", "EnvConfig", "EvalConfig", "GaitConfig", "PPOConfig", "PriorConfig",
    "RewardConfig", "RewardConstants", "RewardWeights", "RobotConfig", "SelectConfig", "SolverConfig",
    "TorqueLimitConfig", "TrainConfig", "compose_config", "config_json", "discover_gaits", "eval_decimation", "load_gait",
    "joint_names", "load_group_file", "load_robot", "register_schemas", "validate", "with_former_defaults",
]
