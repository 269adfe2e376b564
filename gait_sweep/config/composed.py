"""The composed run config (every group together, with the checks that span groups) and how configs
are loaded: through Hydra (`validate`) or one group file on its own (`load_group_file`); a bad field
raises ConfigError naming its group file and field."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import MISSING, DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from gait_sweep.config.checks import ConfigError, finite_tree
from gait_sweep.config.control import ControlConfig
from gait_sweep.config.environment import EnvConfig
from gait_sweep.config.gait import GAIT_TIMING, GaitConfig
from gait_sweep.config.learning import EvalConfig, PPOConfig, TrainConfig
from gait_sweep.config.reward import ConstraintsConfig, RewardConfig
from gait_sweep.config.robot import RobotConfig

CONF_DIR = Path(__file__).resolve().parent.parent.parent / "conf"  # the Hydra config groups
# the studies' pinned experiments and budgets, on Hydra's search path only when a study asks for them
STUDIES_CONF_DIR = CONF_DIR.parent / "studies" / "conf"
STUDIES_SEARCHPATH = "hydra.searchpath=[pkg://studies.conf]"


@dataclass
class Config:
    robot: RobotConfig = MISSING
    env: EnvConfig = MISSING
    control: ControlConfig = MISSING
    reward: RewardConfig = MISSING
    constraints: ConstraintsConfig = MISSING
    gait: GaitConfig = MISSING
    ppo: PPOConfig = MISSING
    train: TrainConfig = MISSING
    eval: EvalConfig = MISSING
    seed: int = 0
    device: str = "cpu"  # cpu | cuda | cuda:N (the network; physics is MuJoCo on the CPU)
    torch_threads: int = 0  # 0: this job's share of the CPUs (gait_sweep.run.resources)
    evaluate_after_training: bool = True
    analysis_report: bool = True  # a multirun builds SWEEP_DIR/report when it ends (analysis.callback)

    def __post_init__(self) -> None:
        for group in GROUPS:
            finite_tree(group, getattr(self, group))
        if self.torch_threads < 0:
            raise ConfigError(f"torch_threads: must be >= 0 (0: this job's share of the CPUs), got {self.torch_threads}")
        if not re.fullmatch(r"cpu|cuda(:\d+)?", self.device):
            raise ConfigError(f"device: cpu, cuda or cuda:N, got {self.device!r}")
        if not 0 <= self.seed < 2**32:
            raise ConfigError(f"seed: must be in [0, 2^32) (numpy's seed range), got {self.seed}")
        if self.ppo.actor_heads and not self.env.gait_slots:
            raise ConfigError("ppo.actor_heads: the heads are chosen by the gait slot, so env.gait_slots must name "
                              "the gaits")
        if self.env.command.curriculum.enabled and self.reward.weights.lin_vel <= 0:
            raise ConfigError("env.command.curriculum.enabled: the curriculum judges tracking by the lin_vel "
                              f"reward, but reward.weights.lin_vel is {self.reward.weights.lin_vel}")
        prior = self.control.prior
        if prior.swing_flexion > 0 and not (prior.enabled and self.gait.has_reference):
            why = "the prior is off (control.prior.kp = 0)" if not prior.enabled else f"gait {self.gait.name} has no reference"
            raise ConfigError(f"control.prior.swing_flexion: {prior.swing_flexion} makes the fading prior follow the "
                              f"gait, but {why}")
        if prior.enabled and prior.end_iteration >= self.train.max_iterations:
            raise ConfigError(f"control.prior.end_iteration: {prior.end_iteration} must be below "
                              f"train.max_iterations ({self.train.max_iterations}), so training ends pure torque "
                              f"(a shorter run: lower control.prior.end_iteration, or switch the prior off with "
                              f"control.prior.kp=0 control.prior.kd=0)")
        self._check_distill()
        self._check_init_policy()
        gate = self.reward.constants
        if gate.gait_gate_from_iteration > 0 and gate.gait_gate == "none":
            raise ConfigError(f"reward.constants.gait_gate_from_iteration: {gate.gait_gate_from_iteration} delays "
                              f"r_gg's gate, but reward.constants.gait_gate is 'none'")
        if gate.gait_gate_floor > 0 and gate.gait_gate == "none":
            raise ConfigError(f"reward.constants.gait_gate_floor: {gate.gait_gate_floor} is a floor under r_gg's "
                              f"gate, but reward.constants.gait_gate is 'none'")
        if gate.gait_gate_ramp_iterations > 0 and gate.gait_gate == "none":
            raise ConfigError(f"reward.constants.gait_gate_ramp_iterations: {gate.gait_gate_ramp_iterations} ramps "
                              f"r_gg's gate in, but reward.constants.gait_gate is 'none'")
        if gate.gait_error_form != "set" and gate.gait_error_sigma == 0.0:
            raise ConfigError(f"reward.constants.gait_error_form: {gate.gait_error_form!r} shapes the gait-error "
                              f"factor, but reward.constants.gait_error_sigma is 0 (the factor is off)")
        if gate.gait_overlap_after_s > 0 and gate.gait_error_form != "transition":
            raise ConfigError(f"reward.constants.gait_overlap_after_s: {gate.gait_overlap_after_s} delays the "
                              f"overlap's tolerance, which only the transition form has "
                              f"(reward.constants.gait_error_form=transition)")
        if gate.gait_overlap_after_s > 0 and self.gait.mode != "free":
            raise ConfigError(f"reward.constants.gait_overlap_after_s: {gate.gait_overlap_after_s} times how long "
                              f"the free tracker has held its set, but gait.mode is {self.gait.mode!r}")
        gated_from = gate.gait_gate_from_iteration + gate.gait_gate_ramp_iterations
        if gate.gait_gate != "none" and gated_from >= self.train.max_iterations:
            field = "gait_gate_ramp_iterations" if gate.gait_gate_ramp_iterations else "gait_gate_from_iteration"
            raise ConfigError(f"reward.constants.{field}: the gate is fully on from iteration {gated_from} "
                              f"(gait_gate_from_iteration {gate.gait_gate_from_iteration} + "
                              f"gait_gate_ramp_iterations {gate.gait_gate_ramp_iterations}), which must be below "
                              f"train.max_iterations ({self.train.max_iterations}), so training ends under the gate "
                              f"(ungated throughout: reward.constants.gait_gate=none)")
        eval_decimation(self)
        limit = self.control.torque_limit
        if limit.enabled and limit.end_iteration >= self.train.max_iterations:
            raise ConfigError(f"control.torque_limit.end_iteration: {limit.end_iteration} must be below "
                              f"train.max_iterations ({self.train.max_iterations}), so training ends at the peak")

    def _check_init_policy(self) -> None:
        """A policy started from an exported one acts as it did: in the plain action space, at full torque."""
        if self.train.init_policy:
            self._check_plain_action_space("train.init_policy", "the exported policy acts",
                                           prior_hint="; train=finetune does so")

    def _check_distill(self) -> None:
        """A distillation runs in the plain action space its teachers act in (which teacher teaches which
        gait is read from their sidecars: gait_sweep.run.distill.load_teachers)."""
        if self.train.distilling:
            self._check_plain_action_space("train.distill.teachers", "the teachers act", when=" while distilling")

    def _check_plain_action_space(self, field: str, who: str, when: str = "", prior_hint: str = "") -> None:
        """Policies trained elsewhere meet neither the fading PD prior nor the torque-limit curriculum."""
        if self.control.prior.enabled:
            raise ConfigError(f"{field}: {who} in the plain action space, so the fading PD prior must be off{when} "
                              f"(control.prior.kp=0 control.prior.kd=0{prior_hint})")
        if self.control.torque_limit.enabled:
            raise ConfigError(f"{field}: {who} at the full torque limit, so the torque-limit curriculum must be "
                              f"off{when} (control.torque_limit.start_fraction=1)")


GROUPS = ("robot", "env", "control", "reward", "constraints", "gait", "ppo", "train", "eval")


# Fields whose schema default is not what runs computed before the field existed: a run's config file
# without the field is read with the value it ran with, so its config hash stays the same
FORMER_DEFAULTS = {"eval.standstill_first": False, "eval.physics_timestep": None}


def with_former_defaults(file_cfg: DictConfig) -> DictConfig:
    """A run's stored config with FORMER_DEFAULTS filled in where the file has no such field."""
    out = file_cfg.copy()
    for key, value in FORMER_DEFAULTS.items():
        if OmegaConf.select(out, key, default=MISSING) is MISSING:
            with open_dict(out):
                OmegaConf.update(out, key, value, force_add=True)
    return out


def eval_decimation(cfg: Config) -> tuple[float, int]:
    """The evaluation's physics step and physics steps per policy step: eval.physics_timestep, which
    must split the policy step env.dt into whole steps, or the training's own where that is finer
    (or eval.physics_timestep is None)."""
    ts = cfg.eval.physics_timestep
    if ts is None or ts >= cfg.env.timestep:
        return cfg.env.timestep, cfg.env.decimation
    ratio = cfg.env.dt / ts
    if abs(ratio - round(ratio)) > 1e-6 * ratio or round(ratio) < 1:
        raise ConfigError(f"eval.physics_timestep: {ts:g} s does not split the policy step env.dt = {cfg.env.dt:g} s "
                          f"(env.timestep x env.decimation) into whole physics steps (eval.physics_timestep=null "
                          f"evaluates at the training's step)")
    return ts, int(round(ratio))


def register_schemas() -> None:
    ConfigStore.instance().store(name="gait_sweep_schema", node=Config)


def _source(path: str) -> str:
    """Where a field's value came from: the command-line override that set it, else its group file
    (Hydra's chosen option, looked up on its search path). `path` is the dotted field, e.g.
    reward.weights.lin_vel or env.command.vx[1]."""
    try:
        hc = HydraConfig.get()
    except ValueError:  # composed outside a Hydra app
        return "the composed config"
    field = path.split("[", 1)[0]
    for item in hc.overrides.task:
        key = str(item).split("=", 1)[0].lstrip("+~")
        if key in GROUPS or key not in hc.runtime.choices and "/" in key:
            continue  # a group choice (gait=trot): its values come from that group's file
        if field == key or field.startswith(key + "."):
            return f"command-line override {item}"
    key = field.split(".", 1)[0]
    runtime = hc.runtime
    choice = runtime.choices.get(key)
    if not choice:
        return "the composed config"
    for source in runtime.config_sources:
        if source.schema == "file":
            candidate = Path(source.path) / key / f"{choice}.yaml"
            if candidate.is_file():
                return str(candidate)
    return f"{key}/{choice}.yaml"


def _to_object(build, where, prefix: str = ""):
    """Run an OmegaConf build step; a bad field becomes a ConfigError naming its file and field.

    `where(field)` names the source of a dotted field; `prefix` is prepended to OmegaConf's key path.
    """
    try:
        return build()
    except ConfigError as exc:
        raise ConfigError(f"{where(str(exc).split(':', 1)[0])}: {exc}") from None
    except OmegaConfBaseException as exc:
        key = getattr(exc, "full_key", None)
        full_key = prefix + str(key) if key not in (None, "") else prefix.rstrip(".")
        msg = str(exc).splitlines()[0]
        raise ConfigError(f"{where(full_key)}: field '{full_key}': {msg}") from None


def _gait_dirs() -> list[Path]:
    """The gait group's directories on the config search path (a user's --config-dir first), or the
    package's own conf/gait outside a Hydra app."""
    dirs = []
    try:
        for source in HydraConfig.get().runtime.config_sources:
            if source.schema == "file" and (Path(source.path) / "gait").is_dir():
                dirs.append(Path(source.path) / "gait")
    except ValueError:
        pass
    return dirs or [CONF_DIR / "gait"]


def find_gait_file(name: str, dirs: list[Path]) -> Path:
    """The first DIR/<name>.yaml of the gait directories given; ConfigError naming them if none."""
    path = next((d / f"{name}.yaml" for d in dirs if (d / f"{name}.yaml").is_file()), None)
    if path is None:
        raise ConfigError(f"no gait file {name}.yaml in {', '.join(str(d) for d in dirs)}")
    return path


def fill_gait_members(cfg: DictConfig) -> None:
    """A gait set's members (gait.gaits) loaded from their group files into gait.members, each tracked in
    the set's gait.mode and gait.period_s, so that the run's record holds what it trained on; a set whose members are
    already there (a run's record) is left as it is. Errors name the set's entry and the member's file
    and field."""
    gait = cfg.get("gait")
    if gait is None or not gait.get("gaits") or gait.get("members"):
        return
    members = []
    for i, name in enumerate(gait.gaits):
        try:
            path = find_gait_file(name, _gait_dirs())
        except ConfigError as exc:
            raise ConfigError(f"{_source('gait.gaits')}: gait.gaits[{i}]: {exc}") from None
        member = load_gait(path)
        if member.gaits:
            raise ConfigError(f"{_source('gait.gaits')}: gait.gaits[{i}]: {path} is itself a gait set")
        # one policy reads one kind of gait slot: the members are tracked in the set's mode (and, clocked,
        # at the set's stride period)
        members.append(OmegaConf.structured(dataclasses.replace(
            member, **{k: gait.get(k, getattr(member, k)) for k in GAIT_TIMING})))
    with open_dict(cfg):
        cfg.gait.members = members


def validate(cfg: DictConfig) -> Config:
    """Build typed objects from a composed config; a bad field raises ConfigError naming file and field."""
    fill_gait_members(cfg)
    obj = _to_object(lambda: OmegaConf.to_object(cfg), _source)
    assert isinstance(obj, Config)
    _check_gait_slots(obj)
    return obj


def _check_gait_slots(cfg: Config) -> None:
    """Every slot names a gait the run trains (a slot of no gait would be a column of zeros). Checked
    where a config is composed, not in Config itself: an evaluation on a held-out gait keeps the slots."""
    names = [m.name for m in cfg.gait.members] if cfg.gait.is_set else [cfg.gait.name]
    for i, name in enumerate(cfg.env.gait_slots):
        if name not in names:
            raise ConfigError(f"{_source('env.gait_slots')}: env.gait_slots[{i}]: {name!r} is not a gait this run "
                              f"trains ({', '.join(names)})")


def load_group_file(path: str | Path, schema: type, key: str) -> Any:
    """Load and check one group file on its own (outside Hydra) against its schema; errors name the
    file and the field, e.g. `load_group_file("conf/gait/trot.yaml", GaitConfig, "gait")`."""
    path = Path(path)

    def build() -> Any:
        merged = OmegaConf.merge(OmegaConf.structured(schema), OmegaConf.load(path))
        return OmegaConf.to_object(merged)

    return _to_object(build, lambda _key: str(path), prefix=f"{key}.")


def load_robot(path: str | Path) -> RobotConfig:
    robot = load_group_file(path, RobotConfig, "robot")
    assert isinstance(robot, RobotConfig)
    return robot


def load_gait(path: str | Path) -> GaitConfig:
    gait = load_group_file(path, GaitConfig, "gait")
    assert isinstance(gait, GaitConfig)
    return gait


def config_json(cfg: Config) -> str:
    """The resolved config as JSON, for logs that must say what produced them (MCAP metadata)."""
    import dataclasses
    import json

    return json.dumps(dataclasses.asdict(cfg), sort_keys=True)


def discover_gaits(conf_dir: Path = CONF_DIR) -> list[GaitConfig]:
    """Every single gait of the gait group (conf/gait/*.yaml; sets left out), checked, in the paper's table order: by name,
    the run without a reference (`none`) last. A new gait is one new YAML file."""
    gaits = [g for g in (load_gait(p) for p in sorted(Path(conf_dir, "gait").glob("*.yaml"))) if not g.is_set]
    return sorted(gaits, key=lambda g: (g.name == "none", g.name))


def compose_config(overrides: list[str]) -> Config:
    """The typed config for these overrides, as `python -m gait_sweep` would build it (errors name
    the group file, so Hydra's runtime record of the chosen options is set up as an app would)."""
    register_schemas()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
        HydraConfig.instance().set_config(cfg)
        with open_dict(cfg):
            del cfg["hydra"]
        return validate(cfg)
