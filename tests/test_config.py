from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import named_source
from hydra.errors import ConfigCompositionException
from omegaconf.errors import ConfigKeyError, ValidationError

from gait_sweep.config import GROUPS, Config, ConfigError, load_robot

ROOT = Path(__file__).resolve().parent.parent
GROUP_OPTIONS = {group: sorted(p.stem for p in (ROOT / "conf" / group).glob("*.yaml")) for group in GROUPS}


@pytest.mark.parametrize("group,option", [(g, o) for g, opts in GROUP_OPTIONS.items() for o in opts])
def test_every_group_option_composes(compose, group, option):
    # a distillation names its teachers (their files are read when the job starts, not when it composes)
    needs = {("train", "distill"): ["train.distill.teachers=[teacher]"]}.get((group, option), [])
    cfg = compose([f"{group}={option}", *needs])
    assert isinstance(cfg, Config)


@pytest.mark.parametrize("gait", GROUP_OPTIONS["gait"])
@pytest.mark.parametrize("constraints", GROUP_OPTIONS["constraints"])
def test_every_gait_with_every_constraint_set_composes(compose, gait, constraints):
    cfg = compose([f"gait={gait}", f"constraints={constraints}"])
    assert cfg.gait.name == gait and cfg.constraints.name == constraints


def test_default_composition(compose):
    cfg = compose([])
    assert cfg.control.mode == "pd" and cfg.reward.name == "tuned"
    assert cfg.env.dt == pytest.approx(0.02)
    assert cfg.ppo.learning_rate == 5e-4 and cfg.ppo.gamma == 0.998 and cfg.ppo.num_mini_batches == 4
    paper = compose(["reward=paper"]).reward
    assert paper.weights.lin_vel == 130 and paper.weights.orientation == -1000
    assert paper.constants.c_v2 == -4.0 and paper.constants.v_scale_dt
    assert paper.weights.gait == 0.5 and paper.constants.gait_form == "exact"  # eq. 4's 0.5 r_gg
    assert cfg.gait.name == "none" and cfg.constraints.name == "soft"


def test_unknown_group_option_fails(compose):
    with pytest.raises(ConfigCompositionException, match="control"):
        compose(["control=velocity"])


def test_misspelled_key_fails(compose):
    with pytest.raises(ConfigCompositionException):
        compose(["reward.weights.torqe=1.0"])


def test_wrong_type_fails(compose):
    with pytest.raises((ConfigCompositionException, ValidationError, ConfigKeyError)):
        compose(["train.num_envs=many"])


def _robot_yaml(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load((ROOT / "conf" / "robot" / "anymal_c.yaml").read_text())
    edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_robot_yaml_loads():
    robot = load_robot(ROOT / "conf" / "robot" / "anymal_c.yaml")
    assert robot.total_mass == pytest.approx(44.9652)


def test_robot_yaml_missing_field_names_it(tmp_path):
    path = _robot_yaml(tmp_path, lambda d: d["legs"]["LH"]["KFE"].pop("link_mass"))
    with pytest.raises(ConfigError, match=r"robot\.yaml.*legs\.LH\.KFE\.link_mass"):
        load_robot(path)


def test_robot_yaml_non_numeric_field_names_it(tmp_path):
    def edit(d):
        d["base"]["mass"] = "heavy"

    with pytest.raises(ConfigError, match=r"robot\.yaml.*base\.mass"):
        load_robot(_robot_yaml(tmp_path, edit))


def test_robot_yaml_short_vector_names_it(tmp_path):
    def edit(d):
        d["legs"]["RF"]["HFE"]["anchor"] = [0.1, 0.2]

    with pytest.raises(ConfigError, match=r"legs\.RF\.HFE\.anchor"):
        load_robot(_robot_yaml(tmp_path, edit))


def _run_main(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, HYDRA_FULL_ERROR="0")
    return subprocess.run([sys.executable, "-m", "gait_sweep", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_cli_rejects_bad_robot_field_before_training(tmp_path):
    """A bad value in a group file stops the CLI at start, naming the field; nothing is trained."""
    out = tmp_path / "run"
    r = _run_main(["robot.base.mass=abc", "train=smoke", f"hydra.run.dir={out}"], tmp_path)
    assert r.returncode != 0
    assert "robot.base.mass" in r.stderr
    assert not list(out.glob("model_*.pt"))


@pytest.mark.slow
def test_cli_rejects_robot_file_with_missing_field(tmp_path):
    """A user's robot file (on an extra config dir) that lacks a field is named with the field."""
    broken = _robot_yaml(tmp_path, lambda d: d["foot"].pop("radius"))
    (tmp_path / "extra" / "robot").mkdir(parents=True)
    broken.rename(tmp_path / "extra" / "robot" / "broken.yaml")
    out = tmp_path / "run"
    r = _run_main(["--config-dir", str(tmp_path / "extra"), "robot=broken", "train=smoke",
                   f"hydra.run.dir={out}"], tmp_path)
    assert r.returncode == 2, r.stderr
    assert "robot.foot.radius" in r.stderr and str(tmp_path / "extra" / "robot" / "broken.yaml") in r.stderr
    assert not list(out.glob("model_*.pt"))


@pytest.mark.parametrize("override, file, message", [
    ("env.decimation=0", "env/flat.yaml", "env.decimation: must be >= 1"),
    ("env.timestep=-0.01", "env/flat.yaml", "env.timestep: must be > 0"),
    ("env.episode_length_s=0.001", "env/flat.yaml", "env.episode_length_s: shorter than one policy step"),
    ("control.kp=-1.0", "control/pd.yaml", "control.kp: must be >= 0"),
    ("control.action_scale=0.0", "control/pd.yaml", "control.action_scale: must be > 0"),
    ("reward.weights.joint_torque=5.0", "reward/tuned.yaml", "reward.weights.joint_torque: a cost term's weight"),
    ("reward.weights.lin_vel=-1.0", "reward/tuned.yaml", "reward.weights.lin_vel: a reward term's weight"),
    ("ppo.gamma=1.5", "ppo/paper.yaml", "ppo.gamma: must be in (0, 1]"),
    ("ppo.schedule=cosine", "ppo/paper.yaml", "ppo.schedule:"),
    ("ppo.actor_hidden_dims=[]", "ppo/paper.yaml", "ppo.actor_hidden_dims:"),
    ("train.num_envs=0", "train/default.yaml", "train.num_envs: must be >= 1"),
    ("train.log_envs=5000", "train/default.yaml", "train.log_envs: between 0 and"),
    ("eval.commands=[[1.0,0.0]]", "eval/paper.yaml", "eval.commands[0]: a triple"),
    ("eval.energy=electric", "eval/paper.yaml", "eval.energy: one of"),
    ("eval.duration_s=0.0", "eval/paper.yaml", "eval.duration_s: must be > 0"),
    ("env.command.vx_levels=[1.0,4.0]", "env/flat.yaml", "env.command.vx_levels[1]: 4.0 lies outside"),
    ("env.command.curriculum.threshold=1.5", "env/flat.yaml", "env.command.curriculum.threshold: must be in"),
    ("env.command.curriculum.step=0.0", "env/flat.yaml", "env.command.curriculum.step: must be > 0"),
    ("env.command.resample_s=[5.0,2.0]", "env/flat.yaml", "env.command.resample_s: needs 0 < low <= high"),
    ("env.command.curriculum.enabled=true env.command.curriculum.start_max=5.0", "env/flat.yaml",
     "env.command.curriculum.start_max: 5.0 lies outside"),
    ("reward.scale=0.0", "reward/tuned.yaml", "reward.scale: must be > 0"),
    ("env.command.curriculum.enabled=true reward.weights.lin_vel=0.0", "env/flat.yaml",
     "env.command.curriculum.enabled: the curriculum judges tracking by the lin_vel"),
    ("reward.constants.gait_gate=speed", "reward/tuned.yaml", "reward.constants.gait_gate:"),
    ("reward.constants.gait_gate_from_iteration=-5", "reward/tuned.yaml",
     "reward.constants.gait_gate_from_iteration: must be >= 0"),
    ("reward.constants.gait_gate=none reward.constants.gait_gate_from_iteration=300", "reward/tuned.yaml",
     "reward.constants.gait_gate_from_iteration: 300 delays r_gg's gate, but"),
    ("reward.constants.gait_gate_floor=1.0", "reward/tuned.yaml", "reward.constants.gait_gate_floor: must be in [0, 1)"),
    ("reward.constants.gait_gate=none reward.constants.gait_gate_floor=0.25", "reward/tuned.yaml",
     "reward.constants.gait_gate_floor: 0.25 is a floor under r_gg's gate, but"),
    ("reward.constants.gait_gate_from_iteration=5000", "reward/tuned.yaml",
     "reward.constants.gait_gate_from_iteration: the gate is fully on from iteration 5000"),
    ("reward.constants.gait_error_sigma=-0.5", "reward/tuned.yaml", "reward.constants.gait_error_sigma: must be >= 0"),
    ("reward.constants.gait_error_form=smooth", "reward/tuned.yaml", "reward.constants.gait_error_form: one of"),
    ("reward.constants.gait_error_form=transition", "reward/tuned.yaml",
     "reward.constants.gait_error_form: 'transition' shapes the gait-error factor, but"),
    ("reward.constants.gait_error_sigma=0.25 reward.constants.gait_overlap_after_s=0.04", "reward/tuned.yaml",
     "reward.constants.gait_overlap_after_s: 0.04 delays the overlap's tolerance, which only the transition form"),
    ("reward.constants.gait_error_sigma=0.25 reward.constants.gait_error_form=transition "
     "reward.constants.gait_overlap_after_s=0.04 gait=trot gait.mode=clocked", "reward/tuned.yaml",
     "reward.constants.gait_overlap_after_s: 0.04 times how long the free tracker has held its set, but gait.mode"),
    ("reward.constants.gait_gate_ramp_iterations=-1", "reward/tuned.yaml",
     "reward.constants.gait_gate_ramp_iterations: must be >= 0"),
    ("reward.constants.gait_gate=none reward.constants.gait_gate_ramp_iterations=150", "reward/tuned.yaml",
     "reward.constants.gait_gate_ramp_iterations: 150 ramps r_gg's gate in, but"),
    ("reward.constants.gait_gate_from_iteration=300 reward.constants.gait_gate_ramp_iterations=400",
     "reward/tuned.yaml", "reward.constants.gait_gate_ramp_iterations: the gate is fully on from iteration 700"),
    ("reward.constants.swing_height_sigma=0.0", "reward/tuned.yaml", "reward.constants.swing_height_sigma: must be > 0"),
    ("reward.weights.swing_height=-1.0", "reward/tuned.yaml", "reward.weights.swing_height: a reward term's weight"),
    ("env.command.curriculum.gait_threshold=1.5", "env/flat.yaml", "env.command.curriculum.gait_threshold: must be in"),
    ("env.command.curriculum.gait_threshold=0.5", "env/flat.yaml",
     "env.command.curriculum.gait_threshold: 0.5 judges the gait before a promotion, but the curriculum is off"),
    ("ppo.min_std=1.5", "ppo/paper.yaml", "ppo.min_std: must be below ppo.init_noise_std"),
    ("ppo.min_std=-0.1", "ppo/paper.yaml", "ppo.min_std: must be >= 0"),
    ("ppo.compile_mode=reduce-overhead", "ppo/paper.yaml", "ppo.compile_mode: one of"),
])
def test_out_of_range_values_name_file_and_field(compose, override, file, message):
    with pytest.raises(ConfigError) as err:
        compose(override.split(" "))
    assert named_source(override.split(" "), file, message) in str(err.value) and message in str(err.value)


@pytest.mark.parametrize("group, name", [("env", "flat"), ("control", "pd"), ("reward", "paper"),
                                         ("constraints", "soft"), ("ppo", "paper"), ("train", "default"),
                                         ("eval", "paper")])
def test_schema_defaults_are_the_group_file_they_describe(group, name):
    """One source per default: each schema's defaults equal the group file they stand for (the default
    choice, or the paper's where the default choice is tuned), so no default hides in two places."""
    import dataclasses

    from gait_sweep.config import CONF_DIR, load_group_file
    from gait_sweep.config.composed import Config

    schema = {f.name: f.type for f in dataclasses.fields(Config)}[group]
    schema = getattr(importlib.import_module("gait_sweep.config"), schema) if isinstance(schema, str) else schema
    assert load_group_file(CONF_DIR / group / f"{name}.yaml", schema, group) == schema()


def test_gait_sweep_names_every_command_line_in_one_screen(capsys):
    """Every module with a command line is a command of `gait-sweep` (but the animation's renderer
    process, which the report starts), every command has a main, and the help fits a screen."""
    import importlib
    from pathlib import Path

    from gait_sweep.cli import COMMANDS, dispatch

    root = Path(__file__).resolve().parent.parent
    modules = {".".join(p.relative_to(root).with_suffix("").parts) for pkg in ("gait_sweep", "analysis", "studies")
               for p in (root / pkg).rglob("*.py") if 'if __name__ == "__main__"' in p.read_text()}
    named = {c.module for c in COMMANDS.values()}
    assert modules - {"analysis.render.animation", "gait_sweep.__main__", "analysis.__main__"} <= named, sorted(modules - named)
    assert all(callable(importlib.import_module(c.module).main) for c in COMMANDS.values())
    assert dispatch(["--help"]) == 0
    out = capsys.readouterr().out
    assert len(out.splitlines()) < 60 and "--cfg job" in out and "--hydra-help" in out
    assert all(f"  {name} " in out for name in COMMANDS)
    assert dispatch(["gait=trot"]) is None and dispatch(["train", "gait=trot"]) is None  # training: Hydra's


@pytest.mark.slow
def test_the_training_commands_help_lists_its_config_groups():
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "gait_sweep", "train", "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "gait: all, canter, half_bound, none, pace, rotary_gallop, trot" in r.stdout
    assert len(r.stdout.splitlines()) < 60


def test_the_laptop_grids_share_the_papers_rows_and_the_torque_grid_its_budget():
    """experiment=laptop takes its rows, constraint sets and seeds from experiment=paper (one list of grid
    gaits) and its budget from the action space: under control=torque the default budget, so the fading
    prior ends with 350 pure-torque iterations to go."""
    from hydra import compose, initialize_config_dir

    from gait_sweep.config import CONF_DIR, discover_gaits, register_schemas, validate

    register_schemas()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        grids = {name: compose(config_name="config", overrides=[f"+experiment={name.split()[0]}", *name.split()[1:]],
                               return_hydra_config=True)
                 for name in ("paper", "laptop", "laptop control=torque")}
        params = {name: dict(c.hydra.sweeper.params) for name, c in grids.items()}
        assert params["laptop"] == params["paper"] == params["laptop control=torque"]
        rows = params["paper"]["gait"].split(",")
        assert sorted(rows) == sorted(g.name for g in discover_gaits()) and len(rows) == 6
        torque = validate(compose(config_name="config", overrides=["+experiment=laptop", "control=torque", "gait=pace"]))
        laptop = validate(compose(config_name="config", overrides=["+experiment=laptop"]))
    assert torque.control.mode == "torque" and torque.reward.name == "tuned_torque"
    assert torque.train.max_iterations == 650 and torque.control.prior.end_iteration == 300
    assert torque.control.prior.kp == 80.0 and torque.control.prior.kd == 2.0  # control=pd's gains
    assert torque.env.command.resample_s == [3.0, 7.0]  # control=torque's within-episode commands
    assert torque.env.nthread == 1 and torque.torch_threads == 1
    assert laptop.control.mode == "pd" and laptop.train.max_iterations == 350


def test_torque_output_tracks_the_gait_on_a_clock_with_the_gait_error_unless_a_gait_file_says_otherwise(
        compose, tmp_path):
    """control=torque's gait recipe: the clock at 0.3 s and the gait-error factor (transition form,
    sigma 0.25); control=pd keeps the paper's free tracker and no factor; a gait file that names its own
    mode keeps it (the gait group merges after control's)."""
    (tmp_path / "gait").mkdir()
    (tmp_path / "gait" / "free_pace.yaml").write_text("name: free_pace\nsequence: [[LF, LH], [RF, RH]]\nmode: free\n")
    torque, pd = compose(["control=torque", "gait=pace"]), compose(["gait=pace"])
    own = compose(["control=torque", "gait=free_pace", f"hydra.searchpath=[file://{tmp_path}]"])
    assert (torque.gait.mode, torque.gait.period_s) == ("clocked", 0.3)
    assert (torque.reward.constants.gait_error_sigma, torque.reward.constants.gait_error_form) == (0.25, "transition")
    assert (pd.gait.mode, pd.reward.constants.gait_error_sigma, pd.reward.constants.gait_error_form) == ("free", 0.0, "set")
    assert own.gait.mode == "free" and own.reward.constants.gait_error_sigma == 0.25
