"""Training: rsl-rl's OnPolicyRunner over GaitEnv, with TensorBoard and checkpoints in the run directory."""

from __future__ import annotations

import contextlib
import copy
import functools
import io
import os
import random
import time
from pathlib import Path

import numpy as np
import torch
from rsl_rl.runners import DistillationRunner, OnPolicyRunner

from gait_sweep.config import Config, config_json
from gait_sweep.logs.mcap_log import KILLED_SUFFIX, PART_SUFFIX, McapLog, finalize_part
from gait_sweep.logs.steplog import StepLogger
from gait_sweep.policy.heads import CLASS_NAME as HEADS
from gait_sweep.policy.mixture import CLASS_NAME as MIXTURE
from gait_sweep.run.resources import cpu_share
from gait_sweep.run.rundir import INIT_RECORD, TEACHERS_RECORD, checkpoints, write_text
from gait_sweep.run.stopping import StopAtIteration
from gait_sweep.run.training_writer import CLASS_NAME as TRAINING_WRITER
from gait_sweep.sim import observations
from gait_sweep.sim.env import GaitEnv, env_device


def runner_config(cfg: Config) -> dict:
    """The rsl-rl 5.x train config for our PPO group (a fresh dict: the runner edits what it gets)."""
    p = cfg.ppo

    def model(hidden: list[int], stochastic: bool) -> dict:
        m = {"class_name": "MLPModel", "hidden_dims": list(hidden), "activation": p.activation,
             "obs_normalization": p.obs_normalization}
        if stochastic and p.actor_experts:
            m.update(class_name=MIXTURE, experts=p.actor_experts, gate_hidden_dims=list(p.actor_gate_hidden_dims))
        if stochastic and p.actor_heads:
            slot = observations.layout(cfg)["gait_slot"]
            m.update(class_name=HEADS, slot_columns=[slot.start, slot.stop])
        if stochastic:
            m["distribution_cfg"] = {"class_name": "GaussianDistribution", "init_std": p.init_noise_std}
            if p.min_std > 0:  # rsl-rl clamps the std into std_range when it builds the distribution
                m["distribution_cfg"]["std_range"] = (p.min_std, 1e6)
        return m

    return copy.deepcopy({
        "num_steps_per_env": cfg.train.num_steps_per_env,
        "save_interval": cfg.train.save_interval,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "actor": model(p.actor_hidden_dims, stochastic=True),
        "critic": model(p.critic_hidden_dims, stochastic=False),
        "algorithm": {
            "class_name": "PPO",
            "learning_rate": p.learning_rate,
            "gamma": p.gamma,
            "lam": p.lam,
            "num_learning_epochs": p.num_learning_epochs,
            "num_mini_batches": p.num_mini_batches,
            "clip_param": p.clip_param,
            "entropy_coef": p.entropy_coef,
            "value_loss_coef": p.value_loss_coef,
            "max_grad_norm": p.max_grad_norm,
            "use_clipped_value_loss": p.use_clipped_value_loss,
            "schedule": p.schedule,
            "desired_kl": p.desired_kl,
            "use_mixed_precision": p.mixed_precision,
        },
        "torch_compile_mode": p.compile_mode,
        "logger": {"class_name": TRAINING_WRITER, "total_iterations": cfg.train.max_iterations},
        "check_for_nan": True,
    })


def quiet(log):
    """rsl-rl's Logger.log without its console block (the training writer prints one line instead)."""
    @functools.wraps(log)
    def logged(*args, **kwargs):
        with contextlib.redirect_stdout(io.StringIO()):
            return log(*args, **kwargs)
    return logged


class IterationClock:
    """Calls the training schedules with each iteration's number at its first env step: rsl-rl's loop
    steps the env num_steps_per_env times per iteration, so the env's step count is the clock (the
    way Isaac Lab's curricula count steps)."""

    def __init__(self, start: int, steps_per_iteration: int, schedules: tuple):
        self.start, self.per_iteration, self.schedules, self.steps = start, steps_per_iteration, schedules, 0
        for set_for in schedules:  # resumes included
            set_for(start)

    def __call__(self) -> None:
        if self.steps and self.steps % self.per_iteration == 0:
            for set_for in self.schedules:
                set_for(self.start + self.steps // self.per_iteration)
        self.steps += 1


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def unwritable(path: str, exc: Exception) -> OSError:
    """An OSError for a file a library failed to write without saying why: a full disk when its file
    system has no space left, else the library's own message."""
    import errno
    import shutil

    try:
        full = shutil.disk_usage(Path(path).parent).free == 0
    except OSError:
        full = False
    if full:
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
    return OSError(errno.EIO, f"cannot write ({exc})", path)


class CheckpointError(Exception):
    """A checkpoint that cannot be loaded safely (names the file)."""


ENV_STATE = "env_learning_state"  # a checkpoint's infos entry: GaitEnv.learning_state()


class SafeCheckpoints:
    """A runner whose checkpoints are written atomically and read without executing code.

    rsl-rl saves straight to model_<it>.pt (a kill mid-write leaves a truncated file that looks
    complete) and loads with torch.load(weights_only=False), which runs whatever a pickle asks;
    a checkpoint from someone else's run directory must not be able to do that.
    """

    on_save: tuple = ()  # called before each checkpoint is published (the training MCAP log flushes its chunk)
    stop: StopAtIteration | None = None  # while set, a signal stops training at its iteration's end

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.logger.log = self._at_iteration_end(quiet(self.logger.log))

    def _at_iteration_end(self, log):
        """rsl-rl logs each iteration after its update: the state is whole there, so a stop asked for
        during the iteration checkpoints it and ends training."""
        @functools.wraps(log)
        def logged(*args, **kwargs):
            out = log(*args, **kwargs)
            if self.stop is not None and self.logger.writer is not None:
                it = kwargs["it"]
                self.stop.check(lambda: self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt")))
            return out
        return logged

    def save(self, path: str, infos: dict | None = None) -> None:
        tmp = f"{path}.part"
        try:
            super().save(tmp, {**(infos or {}), ENV_STATE: self.env.learning_state()})
        except RuntimeError as exc:  # torch's writer says only "iostream error": name the file and why
            Path(tmp).unlink(missing_ok=True)
            raise unwritable(tmp, exc) from exc
        for hook in self.on_save:  # the MCAP log's chunk first: a published checkpoint has its data on disk
            hook()
        os.replace(tmp, path)

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True,
             map_location: str | None = None) -> dict:
        try:
            loaded = torch.load(path, weights_only=True, map_location=map_location)
        except Exception as exc:  # noqa: BLE001 - UnpicklingError, a truncated zip, a missing file
            raise CheckpointError(f"{path}: refused or unreadable as a plain-tensor checkpoint "
                                  f"(torch.load weights_only=True): {type(exc).__name__}: {exc}") from None
        self._check_sizes(path, loaded)
        if self.alg.load(loaded, load_cfg, strict):
            self.current_learning_iteration = loaded["iter"]
        return loaded["infos"]

    def _check_sizes(self, path: str, loaded: dict) -> None:
        """A policy trained on other observations (another gait's reference slot, the heading on or
        off) cannot run here; say so with both sizes instead of load_state_dict's tensor list."""
        actor = loaded.get("actor_state_dict", {})
        first = next((v for v in actor.values() if getattr(v, "ndim", 0) == 2), None)
        if first is None or first.shape[1] == self.env.obs_dim:
            return
        cfg = self.env.cfg
        made_with = ""
        record = Path(path).parent / ".hydra" / "config.yaml"
        if record.is_file():
            import yaml

            gait = (yaml.safe_load(record.read_text()) or {}).get("gait", {}).get("name")
            made_with = f"; it was trained with gait={gait} (its run directory's .hydra/config.yaml)"
        raise CheckpointError(f"{path}: its policy takes {first.shape[1]} observations, but this config's env "
                              f"gives {self.env.obs_dim} (gait={cfg.gait.name}, env.observe_heading="
                              f"{str(cfg.env.observe_heading).lower()}){made_with}")


class GaitRunner(SafeCheckpoints, OnPolicyRunner):
    """rsl-rl's PPO runner with safe checkpoints."""


class GaitDistiller(SafeCheckpoints, DistillationRunner):
    """rsl-rl's distillation runner with safe checkpoints that also hold the student as the actor
    (gait_sweep.run.distill); its teachers are loaded from their ONNX files when it is built."""

    def __init__(self, *args, **kwargs):
        from gait_sweep.run.distill import with_actor

        super().__init__(*args, **kwargs)
        self.alg.save = with_actor(self.alg.save)
        self.alg.teacher_loaded = True


def make_runner(cfg: Config, run_dir: Path | None, num_envs: int | None = None,
                env_seed: int | None = None, distill: bool = False) -> tuple[GaitRunner, GaitEnv]:
    """The env and its runner: PPO, or with distill (train.distill.teachers set) the distillation of the
    teachers, whose checkpoints the PPO runner of evaluation reads as its own."""
    seed_everything(cfg.seed)
    threads = cfg.torch_threads or cpu_share()
    torch.set_num_threads(threads)
    env = GaitEnv(cfg, num_envs or cfg.train.num_envs, device=env_device(cfg),
                  seed=cfg.seed if env_seed is None else env_seed, member_obs=distill)
    log_dir = str(run_dir) if run_dir else None
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints both networks in full
        if distill:
            from gait_sweep.run.distill import distillation_config, load_teachers

            train_cfg = distillation_config(cfg, runner_config(cfg), load_teachers(cfg), threads)
            runner = GaitDistiller(env, train_cfg, log_dir=log_dir, device=cfg.device)
        else:
            runner = GaitRunner(env, runner_config(cfg), log_dir=log_dir, device=cfg.device)
    learner = (f"student {cfg.ppo.actor_hidden_dims} of {len(cfg.train.distill.teachers)} teachers" if distill else
               f"actor {cfg.ppo.actor_hidden_dims}, critic {cfg.ppo.critic_hidden_dims}")
    print(f"env: {env.num_envs} x ANYmal C, obs {env.obs_dim}, control={cfg.control.mode}, "
          f"reward={cfg.reward.name}; {learner}", flush=True)
    runner.logger.git_status_repos = [str(Path(__file__).resolve())]
    return runner, env


def train(cfg: Config, run_dir: Path) -> None:
    """Train for cfg.train.max_iterations, saving checkpoints every train.save_interval iterations.

    A run directory that already holds checkpoints (a job that was killed) resumes from its last one:
    weights, optimiser state and iteration count continue, TensorBoard events from after that
    checkpoint are purged (so nothing is counted twice) and the earlier MCAP log is kept beside a new
    one, train_from_<it>.mcap.
    """
    run_dir.mkdir(parents=True, exist_ok=True)
    runner, env = make_runner(cfg, run_dir, distill=cfg.train.distilling)
    start = _starting_point(cfg, run_dir, runner, env)
    env.before_step = IterationClock(start, cfg.train.num_steps_per_env, training_schedules(cfg, env))
    _finalise_earlier_logs(run_dir)
    if start >= cfg.train.max_iterations:
        env.close()
        return
    _learn(cfg, run_dir, runner, env, start)


def _starting_point(cfg: Config, run_dir: Path, runner, env: GaitEnv) -> int:
    """The first iteration to train: after the run's last checkpoint (its own, or the one a shorter run
    it extends left), else 0 with the actor started from train.init_policy where one is named."""
    resume = None
    if cfg.train.distilling:
        from gait_sweep.run.distill import RESUME, load_teachers, teachers_record

        resume = RESUME
        write_text(run_dir / TEACHERS_RECORD, teachers_record(load_teachers(cfg)))
    found = checkpoints(run_dir)
    if not found and cfg.train.extend_from:
        from gait_sweep.run.extend import copy_source, read_source

        copy_source(read_source(cfg), run_dir)
        found = checkpoints(run_dir)
        print(f"extended from {cfg.train.extend_from}", flush=True)
    if found:
        infos = runner.load(str(found[-1]), load_cfg=resume) or {}
        if ENV_STATE in infos:  # older checkpoints: the curriculum starts again from its start
            env.restore_learning_state(infos[ENV_STATE])
        start = runner.current_learning_iteration + 1
        runner.current_learning_iteration = start
        if start < cfg.train.max_iterations:
            print(f"resuming from {found[-1].name}: iterations {start}..{cfg.train.max_iterations - 1}", flush=True)
        else:
            print(f"training already complete ({found[-1].name})", flush=True)
        return start
    if cfg.train.init_policy:
        from gait_sweep.run.warmstart import init_record, read_init_policy, start_actor

        init = read_init_policy(cfg)
        start_actor(runner.alg.get_policy(), init)
        write_text(run_dir / INIT_RECORD, init_record(init))
        print(f"actor started from {init.sidecar}", flush=True)
    return 0


def _finalise_earlier_logs(run_dir: Path) -> None:
    """An earlier segment's MCAP log that was killed, or failed to close, made whole; also when training
    itself is complete (a failure at the log's close must not leave the .part for good)."""
    unfinished = sorted(run_dir.glob("*.mcap" + PART_SUFFIX)) + sorted(run_dir.glob(f"*.mcap{PART_SUFFIX}{KILLED_SUFFIX}"))
    for part in unfinished:
        print(f"finalised {finalize_part(part).name} from the earlier run's {part.name}", flush=True)


def _learn(cfg: Config, run_dir: Path, runner, env: GaitEnv, start: int) -> None:
    """Iterations start..max_iterations-1, with this segment's MCAP log of train.log_envs envs, stopped by
    a signal at an iteration's end."""
    log = steps = None
    if cfg.train.log_envs > 0:
        name = "train.mcap" if start == 0 else f"train_from_{start}.mcap"
        log = McapLog(run_dir / name, metadata={"gait_sweep.config": {"json": config_json(cfg)},
                                                "gait_sweep.training": {"logged_envs": str(cfg.train.log_envs),
                                                                        "first_iteration": str(start)}})
        steps = StepLogger(env, log, np.arange(cfg.train.log_envs))
        runner.on_save = (log.flush,)  # a resumed run's log then holds everything up to its checkpoint
    t0 = time.time()
    finished = False
    try:
        with StopAtIteration() as runner.stop:
            runner.learn(cfg.train.max_iterations - start, init_at_random_ep_len=True)
            finished = True
    finally:
        runner.stop = None
        env.close()
        if log is not None:
            log.close(complete=finished)
    wall = time.time() - t0
    note = (f" (MCAP logging of {cfg.train.log_envs} env: {steps.seconds:.1f} s, {100 * steps.seconds / wall:.1f}%)"
            if steps else "")
    print(f"training took {wall:.1f} s{note}", flush=True)


def training_schedules(cfg: Config, env: GaitEnv) -> tuple:
    """The training-time schedules (config-checked), each a function of the iteration: the fading PD
    prior's weight and the torque-limit curriculum (torque mode), both ending before training does so
    that late training, selection and evaluation run the plain action space; r_gg's gate, switched on
    at reward.constants.gait_gate_from_iteration (over gait_gate_ramp_iterations); and a gait set's
    staged draw (gait.stages)."""
    prior, limit = cfg.control.prior, cfg.control.torque_limit
    hooks = []
    if prior.enabled:
        hooks.append(lambda it: env.actuation.set_prior_weight(prior.beta(it)))
    if limit.enabled:
        hooks.append(lambda it: env.actuation.set_torque_limit_fraction(limit.fraction(it)))
    if cfg.reward.constants.gait_gate_from_iteration > 0 or cfg.reward.constants.gait_gate_ramp_iterations > 0:
        hooks.append(env.rewards.set_iteration)
    if cfg.gait.stages:
        hooks.append(env.gait.set_iteration)
    return tuple(hooks)
