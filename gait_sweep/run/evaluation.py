"""Evaluation protocol (Section 5): run a checkpoint for 10 s at each eval command.

Its command line is gait_sweep.run.evaluate (`gait-sweep evaluate RUN_DIR [--checkpoint PATH]
[--duration S] [eval overrides]`), which re-reads the run's own config (RUN_DIR/.hydra/config.yaml). Without
--checkpoint it evaluates the run's chosen checkpoint (RUN_DIR/selection.json, see gait_sweep.run.selection)
or, if none was chosen, the last one. Per command it
reports the mean forward speed, the mean horizontal tracking error, whether (and when, and why) the
run was aborted under the final-evaluation abort set (`eval.aborts`, footnote 3), and with a gait the
fraction of time the measured contact set equals the desired one, the footfall order it produced and a
contact diagram. Results go to RUN_DIR/eval.json and eval.mcap; another checkpoint, duration or eval
setting writes RUN_DIR/eval_model_N.json, eval_3s.json, eval_speed_sweep.json ... (and .mcap) beside
them, never over them.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import torch

from gait_sweep.config import DIAGRAM_LEGS, LEGS, Config, config_json, eval_decimation
from gait_sweep.logs.mcap_log import McapLog
from gait_sweep.logs.steplog import StepLogger
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS, cost_of_transport
from gait_sweep.mdp.footfall import classify
from gait_sweep.run.outcome import CommandResult, EpisodeResult, EvalResult, command_label
from gait_sweep.run.resources import cpu_share, onnx_session
from gait_sweep.run.train import make_runner
from gait_sweep.sim.records import StepRecord

DIAGRAM_S = 1.0  # seconds of contact history printed per command


def contact_label(mask: np.ndarray) -> str:
    """'LF+RH' for a contact set given as a (4,) bool mask; '-' for none."""
    legs = [leg for leg, on in zip(LEGS, mask) if on]
    return "+".join(legs) if legs else "-"


def footfall_order(contacts: np.ndarray, max_sets: int = 12) -> list[str]:
    """The distinct contact sets a (T, 4) bool history passed through, in order, the last max_sets."""
    change = np.ones(len(contacts), dtype=bool)
    change[1:] = np.any(contacts[1:] != contacts[:-1], axis=1)
    return [contact_label(c) for c in contacts[change][-max_sets:]]


def contact_diagram(contacts: np.ndarray) -> list[str]:
    """One text row per leg in DIAGRAM_LEGS order: '#' in contact, '.' in the air, one character per
    policy step."""
    return [f"{leg} " + "".join("#" if on else "." for on in contacts[:, LEGS.index(leg)]) for leg in DIAGRAM_LEGS]


class _EpisodeStats:
    """Accumulates, per env and before any reset, what the evaluation reports (a GaitEnv step hook)."""

    def __init__(self, env, steps: int):
        n = env.num_envs
        self.alive = np.ones(n, dtype=bool)
        self.abort_time = np.full(n, np.nan)
        self.abort_reason = np.array([""] * n, dtype=object)
        self.speed_sum, self.err_sum, self.match_sum = np.zeros(n), np.zeros(n), np.zeros(n)
        self.alive_steps = np.zeros(n)
        self.stance_steps = np.zeros((n, 4))
        self.touchdowns = np.zeros((n, 4))
        # every physics step's contacts, which the footfalls are named from: a touchdown's time to the step
        self.substep_contacts = np.zeros((steps, n, env.cfg.env.decimation, 4), dtype=bool)
        self.physics_dt = env.dt / env.cfg.env.decimation
        self.start_xy = np.array(env.host(env.qpos[:, :2]))
        self.end_xy = self.start_xy.copy()
        self.energy = np.zeros(tuple(env.energy.shape))
        self.dt = env.dt
        self.t = 0

    @property
    def contacts(self) -> np.ndarray:
        """(steps, N, 4): each policy step's contacts, those of its last physics step."""
        return self.substep_contacts[:, :, -1]

    def on_step(self, rec: StepRecord) -> None:
        a, s = self.alive, rec.signals
        self.speed_sum += a * s.base_lin_vel[:, 0]
        self.err_sum += a * np.linalg.norm((s.base_lin_vel - s.lin_vel_cmd)[:, :2], axis=1)
        self.match_sum += a * rec.gait_match
        self.alive_steps += a
        self.stance_steps += a[:, None] * s.contact
        self.touchdowns += a[:, None] * s.touchdown
        self.substep_contacts[self.t] = rec.physics.foot_contact
        self.end_xy[a] = rec.qpos[a, :2]
        self.energy[a] = rec.energy[a]
        self.t += 1
        ended = rec.ended & a
        if ended.any():
            self.abort_time[ended] = self.t * self.dt
            self.abort_reason[ended] = [",".join(rec.abort_names(i)) for i in np.flatnonzero(ended)]
            self.alive &= ~ended


def _mean_defined(values: list) -> float | None:
    defined = [v for v in values if v is not None]
    return float(np.mean(defined)) if defined else None


class OnnxPolicy:
    """An exported policy (gait_sweep.policy.export's policy.onnx) as the env's policy: observations in, actions out."""

    def __init__(self, path: Path, threads: int = 1):
        self.session = onnx_session(path, threads)
        self.input = self.session.get_inputs()[0].name

    def __call__(self, obs) -> torch.Tensor:
        x = obs["policy"].detach().cpu().numpy().astype(np.float32)
        return torch.from_numpy(self.session.run(None, {self.input: x})[0])


def load_policy(runner, checkpoint: Path, threads: int = 1):
    """The deterministic policy of a checkpoint (model_N.pt, through the runner) or of an exported
    policy.onnx (through onnxruntime on `threads` threads, the runner unused)."""
    if checkpoint.suffix == ".onnx":
        return OnnxPolicy(checkpoint, threads)
    runner.load(str(checkpoint), load_cfg={"actor": True}, strict=True)
    return runner.get_inference_policy()


def evaluation_env(cfg: Config, checkpoint: Path, num_envs: int, duration_s: float):
    """(env, policy, cfg) of an evaluation: the env at eval.physics_timestep under the final-evaluation
    abort set, its episodes outlasting duration_s so that only aborts end them, and the checkpoint's
    deterministic policy; cfg is the config the env runs."""
    timestep, decimation = eval_decimation(cfg)
    env_cfg = dataclasses.replace(cfg.env, episode_length_s=duration_s + 1.0, timestep=timestep, decimation=decimation)
    cfg = dataclasses.replace(cfg, env=env_cfg, constraints=cfg.eval.aborts)
    runner, env = make_runner(cfg, run_dir=None, num_envs=num_envs, env_seed=cfg.eval.seed)
    return env, load_policy(runner, Path(checkpoint), cfg.torch_threads or cpu_share()), cfg


def grid_env(cfg: Config, checkpoint: Path, duration_s: float):
    """(env, policy, cfg, commands, gait_of): evaluation_env set to the eval grid and reset. A gait set's
    policy is evaluated on every member: the grid once per member, gait-major (gait_of[c] names command
    c's member; None for a single gait), eval.num_envs envs per command, pinned to their member, the
    first of each from the standstill (eval.standstill_first)."""
    members = [m.name for m in cfg.gait.members] if cfg.gait.is_set else [None]
    grid = np.asarray(cfg.eval.grid, dtype=float)
    commands, per = np.tile(grid, (len(members), 1)), cfg.eval.num_envs
    env, policy, cfg = evaluation_env(cfg, checkpoint, len(commands) * per, duration_s)
    env.set_commands(np.repeat(commands, per, axis=0))
    if cfg.gait.is_set:
        env.gait.pin(np.repeat(np.arange(len(commands)) // len(grid), per))
    if cfg.eval.standstill_first:
        env.start_noise[::per] = 0.0
    env.reset()
    return env, policy, cfg, commands, [members[c // len(grid)] for c in range(len(commands))]


def evaluate_checkpoint(cfg: Config, checkpoint: Path, duration_s: float | None = None,
                        mcap_path: Path | None = None) -> EvalResult:
    """Roll the deterministic policy out at every eval command at once (eval.num_envs per command),
    under the final-evaluation abort set; with mcap_path, every step of every env goes to that file."""
    ev = cfg.eval
    duration = duration_s if duration_s is not None else ev.duration_s
    per, grid_size = ev.num_envs, len(ev.grid)
    timestep, decimation = eval_decimation(cfg)
    env, policy, cfg, commands, gait_of = grid_env(cfg, checkpoint, duration)

    n, steps = env.num_envs, int(round(duration / env.dt))
    mass = float(np.sum(env.model.body_mass))
    log = logger = None
    if mcap_path is not None:
        labels = [(f"{gait_of[i // per]} " if cfg.gait.is_set else "") + f"{command_label(commands[i // per])} #{i % per}"
                  for i in range(n)]
        log = McapLog(mcap_path, metadata=_mcap_metadata(cfg, checkpoint, duration, labels))
        logger = StepLogger(env, log, np.arange(n), labels, one_episode=True)
    stats = _EpisodeStats(env, steps)
    env.add_step_hook(stats.on_step)  # every env
    obs = env.get_observations()
    try:
        with torch.inference_mode():
            for _ in range(steps):
                if not stats.alive.any():
                    break
                obs, _, _, _ = env.step(policy(obs))
    finally:
        if log is not None:
            log.close(complete=stats.t > 0)
    tracked = env.gait.lengths > 0  # per member: it has a reference gait (so a gait match)
    env.close()

    per_command = [_command_result(stats, np.arange(c * per, (c + 1) * per), cmd, env.dt, mass, ev.min_distance_m,
                                   steps, gait_of[c], bool(tracked[c // grid_size])) for c, cmd in enumerate(commands)]
    return EvalResult(
        checkpoint=str(checkpoint), duration_s=duration, physics_timestep=timestep, decimation=decimation,
        standstill_first=ev.standstill_first, min_speed_fraction=ev.min_speed_fraction,
        aborts=list(ev.aborts.aborts), gait=cfg.gait.name,
        gait_sequence=[list(x) for x in cfg.gait.sequence], mass_kg=mass, energy_definitions=list(ENERGY_DEFINITIONS),
        energy_default=ev.energy, min_distance_m=ev.min_distance_m,
        mcap=mcap_path.name if mcap_path is not None else None, commands=per_command,
        mcap_messages=log.messages if logger is not None else None,
        mcap_logging_s=round(logger.seconds, 3) if logger is not None else None,
    )


def _command_result(stats: _EpisodeStats, ids: np.ndarray, cmd: np.ndarray, dt: float, mass: float,
                    min_distance: float, steps: int, gait: str | None, tracked: bool) -> CommandResult:
    """One command's episodes (the envs `ids`) as a CommandResult: per-episode results and their means."""
    runs = [_episode_result(stats, i, dt, mass, min_distance) for i in ids]
    first = ids[0]  # the diagram and footfall order show the command's first env, while it ran
    history = stats.contacts[: int(stats.alive_steps[first]), first]
    return CommandResult(
        command=cmd.tolist(),
        episodes=len(ids),
        success=int(np.sum(stats.alive[ids])),
        aborted=int(np.sum(~stats.alive[ids])),
        mean_forward_speed=float(np.mean([r.mean_forward_speed for r in runs])),
        mean_tracking_error=float(np.mean([r.mean_tracking_error for r in runs])),
        survived_fraction=float(np.mean(stats.alive_steps[ids] / steps)),
        abort_times_s=[r.abort_time_s for r in runs if r.aborted],
        abort_reasons=[r.abort_reason for r in runs if r.aborted],
        distance_m=float(np.mean([r.distance_m for r in runs])),
        energy_j={k: float(np.mean([r.energy_j[k] for r in runs])) for k in ENERGY_DEFINITIONS},
        cot={k: _mean_defined([r.cot[k] for r in runs]) for k in ENERGY_DEFINITIONS},
        duty_factor=np.mean([r.duty_factor for r in runs], axis=0).round(6).tolist(),
        stride_frequency_hz=float(np.mean([r.stride_frequency_hz for r in runs])),
        footfall_order=footfall_order(history),
        contact_diagram=contact_diagram(history[-int(round(DIAGRAM_S / dt)):]),
        runs=runs,
        gait_match=float(np.mean([r.gait_match for r in runs])) if tracked else None,
        gait=gait,
    )


def _episode_result(stats: _EpisodeStats, i: int, dt: float, mass: float, min_distance: float) -> EpisodeResult:
    lived = max(stats.alive_steps[i], 1.0)
    distance = float(np.linalg.norm(stats.end_xy[i] - stats.start_xy[i]))
    energy = dict(zip(ENERGY_DEFINITIONS, stats.energy[i].tolist()))
    return EpisodeResult(
        aborted=bool(not stats.alive[i]),
        abort_time_s=float(stats.abort_time[i]) if not stats.alive[i] else None,
        abort_reason=str(stats.abort_reason[i]),
        time_s=float(stats.alive_steps[i] * dt),
        mean_forward_speed=float(stats.speed_sum[i] / lived),
        mean_tracking_error=float(stats.err_sum[i] / lived),
        gait_match=float(stats.match_sum[i] / lived),
        distance_m=distance,
        energy_j=energy,
        cot={k: cost_of_transport(e, mass, distance, min_distance=min_distance) for k, e in energy.items()},
        duty_factor=(stats.stance_steps[i] / lived).tolist(),
        # touchdowns per second, averaged over the legs: one touchdown per leg per stride
        stride_frequency_hz=float(stats.touchdowns[i].mean() / (lived * dt)),
        footfall=classify(stats.substep_contacts[: int(stats.alive_steps[i]), i].reshape(-1, 4), stats.physics_dt).as_dict(),
    )


def _mcap_metadata(cfg: Config, checkpoint: Path, duration: float, labels: list[str]) -> dict:
    return {
        "gait_sweep.run.evaluation": {"checkpoint": str(checkpoint), "duration_s": duration, "gait": cfg.gait.name,
                                  "aborts": ",".join(cfg.eval.aborts.aborts)},
        "gait_sweep.envs": {f"env{i}": label for i, label in enumerate(labels)},
        "gait_sweep.config": {"json": config_json(cfg)},
    }


def _fmt(x: float | None) -> str:
    return f"{x:8.3f}" if x is not None else f"{'n/d':>8}"


def print_report(result: EvalResult) -> None:
    print(f"evaluation of {result.checkpoint} ({result.duration_s:.0f} s per command, gait {result.gait}, "
          f"aborts {result.aborts})")
    cot_heads = " ".join(f"{'CoT ' + k[:3]:>8}" for k in result.energy_definitions)
    print(f"{'command':>14} {'mean vx':>8} {'trk err':>8} {cot_heads} {'gait':>6} {'stride':>7}  success")
    fraction = result.speed_fraction
    for r in result.commands:
        tracked = len(r.tracked(fraction))
        ab = f"{tracked}/{r.episodes}" + (f" [{r.gait}]" if r.gait is not None else "")
        if r.success > tracked:
            ab += f", stood {r.success - tracked} (below {fraction:g} of the command)"
        if r.abort_times_s:
            ab += f", abort at {min(r.abort_times_s):.2f} s ({r.abort_reasons[0]})"
        match = f"{r.gait_match:6.3f}" if r.gait_match is not None else f"{'-':>6}"
        cots = " ".join(_fmt(r.tracked_cot(k, fraction)) for k in result.energy_definitions)
        print(f"{command_label(r.command):>14} {r.mean_forward_speed:8.3f} {r.mean_tracking_error:8.3f} "
              f"{cots} {match} {r.stride_frequency_hz:5.2f}Hz  {ab}")
    print(f"CoT = E / (m g d), eq. 21-23, energy as {', '.join(result.energy_definitions)} work "
          f"(gait_sweep.mdp.energy), over the successes as in the tables; n/d: none, or travelled < "
          f"{result.min_distance_m:g} m")
    if result.gait_sequence:
        print("reference: " + " > ".join("+".join(s) or "-" for s in result.gait_sequence))
    for r in result.commands:
        duty = " ".join(f"{leg} {d:.2f}" for leg, d in zip(LEGS, r.duty_factor))
        named = ", ".join(f"{n} {k}/{r.episodes}" for n, k in r.named_gaits().items())
        print(f"{(r.gait + ' ') if r.gait else ''}{command_label(r.command)}: duty factor {duty}; footfall order (last sets): "
              f"{' > '.join(r.footfall_order)}; its footfalls name: {named}")
        for row in r.contact_diagram:
            print(f"    {row}")
    if result.mcap:
        print(f"per-step log: {result.mcap} ({result.mcap_messages or 0} messages)")
