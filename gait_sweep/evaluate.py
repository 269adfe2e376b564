"""Evaluation protocol (Section 5, first cut): run a checkpoint for 10 s at each eval command.

`python -m gait_sweep.evaluate RUN_DIR [--checkpoint PATH] [--duration S]` re-reads the run's own
config (RUN_DIR/.hydra/config.yaml) and prints, per command, the mean forward speed, the mean
horizontal tracking error and whether (and when) the run was aborted. Results go to RUN_DIR/eval.json
(the last checkpoint) or RUN_DIR/eval_model_N.json (--checkpoint).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np
import torch
from omegaconf import OmegaConf

from gait_sweep.config import Config, ConfigError, validate
from gait_sweep.train import last_checkpoint, make_runner


def load_run_config(run_dir: Path) -> Config:
    path = Path(run_dir) / ".hydra" / "config.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a gait_sweep run directory (no .hydra/config.yaml)")
    merged = OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.load(path))
    try:
        return validate(merged)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def evaluate_checkpoint(cfg: Config, checkpoint: Path, duration_s: float | None = None) -> dict:
    """Roll the deterministic policy out at every eval command at once (num_envs per command)."""
    ev = cfg.eval
    duration = duration_s if duration_s is not None else ev.duration_s
    commands = np.asarray(ev.commands, dtype=float)
    per = ev.num_envs
    # episodes must outlast the evaluation so that only aborts end them
    env_cfg = dataclasses.replace(cfg.env, episode_length_s=duration + 1.0)
    cfg = dataclasses.replace(cfg, env=env_cfg)
    runner, env = make_runner(cfg, run_dir=None, num_envs=len(commands) * per)
    runner.load(str(checkpoint), load_cfg={"actor": True}, strict=True)
    policy = runner.get_inference_policy()
    env.set_commands(np.repeat(commands, per, axis=0))
    env.reset()

    n, steps = env.num_envs, int(round(duration / env.dt))
    alive = np.ones(n, dtype=bool)
    abort_time = np.full(n, np.nan)
    abort_reason = np.array([""] * n, dtype=object)
    speed_sum = np.zeros(n)
    err_sum = np.zeros(n)
    alive_steps = np.zeros(n)
    obs = env.get_observations()
    with torch.inference_mode():
        for t in range(steps):
            obs, _, dones, extras = env.step(policy(obs))
            s = env.last_signals
            speed_sum += alive * s.base_lin_vel[:, 0]
            err_sum += alive * np.linalg.norm((s.base_lin_vel - s.lin_vel_cmd)[:, :2], axis=1)
            alive_steps += alive
            ended = dones.numpy().astype(bool) & alive
            if ended.any():
                abort_time[ended] = (t + 1) * env.dt
                reasons = env.last_aborts
                abort_reason[ended] = [",".join(k for k, v in reasons.items() if v[i]) for i in np.flatnonzero(ended)]
                alive &= ~ended
    env.close()

    results = {"checkpoint": str(checkpoint), "duration_s": duration, "commands": []}
    for c, cmd in enumerate(commands):
        idx = slice(c * per, (c + 1) * per)
        steps_alive = np.maximum(alive_steps[idx], 1)
        results["commands"].append({
            "command": cmd.tolist(),
            "mean_forward_speed": float(np.mean(speed_sum[idx] / steps_alive)),
            "mean_tracking_error": float(np.mean(err_sum[idx] / steps_alive)),
            "aborted": int(np.sum(~alive[idx])),
            "episodes": per,
            "abort_times_s": [float(x) for x in abort_time[idx] if np.isfinite(x)],
            "abort_reasons": [str(r) for r in abort_reason[idx] if r],
        })
    return results


def print_report(results: dict) -> None:
    print(f"evaluation of {results['checkpoint']} ({results['duration_s']:.0f} s per command)")
    print(f"{'command':>18} {'mean vx':>9} {'track err':>10} {'aborted':>9}")
    for r in results["commands"]:
        cmd = "{" + ", ".join(f"{x:g}" for x in r["command"]) + "}"
        ab = f"{r['aborted']}/{r['episodes']}"
        if r["abort_times_s"]:
            ab += f" at {min(r['abort_times_s']):.2f}s ({r['abort_reasons'][0]})"
        print(f"{cmd:>18} {r['mean_forward_speed']:9.3f} {r['mean_tracking_error']:10.3f} {ab:>9}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m gait_sweep.evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--checkpoint", type=Path, default=None, help="default: the run's last model_*.pt")
    ap.add_argument("--duration", type=float, default=None, help="seconds per command (default: eval config)")
    args = ap.parse_args(argv)
    try:
        cfg = load_run_config(args.run_dir)
    except (ConfigError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    checkpoint = args.checkpoint or last_checkpoint(args.run_dir)
    results = evaluate_checkpoint(cfg, checkpoint, args.duration)
    # eval.json belongs to the run's own (last) checkpoint; others get their own file
    name = "eval.json" if args.checkpoint is None else f"eval_{checkpoint.stem}.json"
    (args.run_dir / name).write_text(json.dumps(results, indent=2))
    print_report(results)


if __name__ == "__main__":
    main()
