"""Evaluation protocol (Section 5): run a checkpoint for 10 s at each eval command.

`python -m gait_sweep.evaluate RUN_DIR [--checkpoint PATH] [--duration S]` re-reads the run's own
config (RUN_DIR/.hydra/config.yaml). Without --checkpoint it evaluates the run's chosen checkpoint
(RUN_DIR/selection.json, see gait_sweep.select) or, if none was chosen, the last one. Per command it
reports the mean forward speed, the mean horizontal tracking error, whether (and when, and why) the
run was aborted under the final-evaluation abort set (`eval.aborts`, footnote 3), and with a gait the
fraction of time the measured contact set equals the desired one, the footfall order it produced and a
contact diagram. Results go to RUN_DIR/eval.json, or RUN_DIR/eval_model_N.json with --checkpoint.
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

from gait_sweep.config import LEGS, Config, ConfigError, validate
from gait_sweep.train import last_checkpoint, make_runner

DIAGRAM_S = 1.0  # seconds of contact history printed per command


def load_run_config(run_dir: Path) -> Config:
    path = Path(run_dir) / ".hydra" / "config.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a gait_sweep run directory (no .hydra/config.yaml)")
    merged = OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.load(path))
    try:
        return validate(merged)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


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
    """One text row per leg: '#' in contact, '.' in the air, one character per policy step."""
    return [f"{leg} " + "".join("#" if on else "." for on in contacts[:, i]) for i, leg in enumerate(LEGS)]


def evaluate_checkpoint(cfg: Config, checkpoint: Path, duration_s: float | None = None) -> dict:
    """Roll the deterministic policy out at every eval command at once (eval.num_envs per command),
    under the final-evaluation abort set."""
    ev = cfg.eval
    duration = duration_s if duration_s is not None else ev.duration_s
    commands = np.asarray(ev.commands, dtype=float)
    per = ev.num_envs
    # episodes must outlast the evaluation so that only aborts end them
    env_cfg = dataclasses.replace(cfg.env, episode_length_s=duration + 1.0)
    cfg = dataclasses.replace(cfg, env=env_cfg, constraints=ev.aborts)
    runner, env = make_runner(cfg, run_dir=None, num_envs=len(commands) * per)
    runner.load(str(checkpoint), load_cfg={"actor": True}, strict=True)
    policy = runner.get_inference_policy()
    env.set_commands(np.repeat(commands, per, axis=0))
    env.reset()

    n, steps = env.num_envs, int(round(duration / env.dt))
    alive = np.ones(n, dtype=bool)
    abort_time = np.full(n, np.nan)
    abort_reason = np.array([""] * n, dtype=object)
    speed_sum, err_sum, match_sum, alive_steps = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    contacts = np.zeros((steps, n, 4), dtype=bool)
    obs = env.get_observations()
    with torch.inference_mode():
        for t in range(steps):
            obs, _, dones, _ = env.step(policy(obs))
            s = env.last_signals
            speed_sum += alive * s.base_lin_vel[:, 0]
            err_sum += alive * np.linalg.norm((s.base_lin_vel - s.lin_vel_cmd)[:, :2], axis=1)
            match_sum += alive * env.gait_match
            alive_steps += alive
            contacts[t] = s.contact
            ended = dones.numpy().astype(bool) & alive
            if ended.any():
                abort_time[ended] = (t + 1) * env.dt
                reasons = env.last_aborts
                abort_reason[ended] = [",".join(k for k, v in reasons.items() if v[i]) for i in np.flatnonzero(ended)]
                alive &= ~ended
    gait_on = env.gait.enabled
    env.close()

    results = {"checkpoint": str(checkpoint), "duration_s": duration, "aborts": list(ev.aborts.aborts),
               "gait": cfg.gait.name, "gait_sequence": [list(x) for x in cfg.gait.sequence], "commands": []}
    diagram_steps = int(round(DIAGRAM_S / env.dt))
    for c, cmd in enumerate(commands):
        idx = slice(c * per, (c + 1) * per)
        steps_alive = np.maximum(alive_steps[idx], 1)
        first = c * per  # the diagram and footfall order show the command's first env, while it ran
        lived = int(alive_steps[first])
        history = contacts[:lived, first]
        entry = {
            "command": cmd.tolist(),
            "mean_forward_speed": float(np.mean(speed_sum[idx] / steps_alive)),
            "mean_tracking_error": float(np.mean(err_sum[idx] / steps_alive)),
            "aborted": int(np.sum(~alive[idx])),
            "episodes": per,
            "survived_fraction": float(np.mean(alive_steps[idx] / steps)),
            "abort_times_s": [float(x) for x in abort_time[idx] if np.isfinite(x)],
            "abort_reasons": [str(r) for r in abort_reason[idx] if r],
            "footfall_order": footfall_order(history),
            "contact_diagram": contact_diagram(history[-diagram_steps:]),
        }
        if gait_on:
            entry["gait_match"] = float(np.mean(match_sum[idx] / steps_alive))
        results["commands"].append(entry)
    return results


def print_report(results: dict) -> None:
    gait = results.get("gait", "none")
    print(f"evaluation of {results['checkpoint']} ({results['duration_s']:.0f} s per command, gait {gait}, "
          f"aborts {results.get('aborts')})")
    print(f"{'command':>18} {'mean vx':>9} {'track err':>10} {'gait match':>11}  aborted")
    for r in results["commands"]:
        cmd = "{" + ", ".join(f"{x:g}" for x in r["command"]) + "}"
        ab = f"{r['aborted']}/{r['episodes']}"
        if r["abort_times_s"]:
            ab += f" at {min(r['abort_times_s']):.2f}s ({r['abort_reasons'][0]})"
        match = f"{r['gait_match']:.3f}" if "gait_match" in r else "-"
        print(f"{cmd:>18} {r['mean_forward_speed']:9.3f} {r['mean_tracking_error']:10.3f} {match:>11}  {ab}")
    if gait != "none":
        print("reference: " + " > ".join("+".join(s) or "-" for s in results["gait_sequence"]))
    for r in results["commands"]:
        cmd = "{" + ", ".join(f"{x:g}" for x in r["command"]) + "}"
        print(f"{cmd}: footfall order (last sets): {' > '.join(r['footfall_order'])}")
        for row in r["contact_diagram"]:
            print(f"    {row}")


def chosen_checkpoint(run_dir: Path) -> Path:
    """The checkpoint gait_sweep.select recorded for this run, else its last one."""
    sel = Path(run_dir) / "selection.json"
    if sel.is_file():
        return Path(run_dir) / json.loads(sel.read_text())["chosen"]
    return last_checkpoint(run_dir)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m gait_sweep.evaluate", description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--checkpoint", type=Path, default=None,
                    help="default: the run's chosen checkpoint (selection.json), else its last")
    ap.add_argument("--duration", type=float, default=None, help="seconds per command (default: eval config)")
    args = ap.parse_args(argv)
    try:
        cfg = load_run_config(args.run_dir)
    except (ConfigError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    checkpoint = args.checkpoint or chosen_checkpoint(args.run_dir)
    results = evaluate_checkpoint(cfg, checkpoint, args.duration)
    # eval.json belongs to the run's own (chosen) checkpoint; others get their own file
    name = "eval.json" if args.checkpoint is None else f"eval_{checkpoint.stem}.json"
    (args.run_dir / name).write_text(json.dumps(results, indent=2))
    print_report(results)


if __name__ == "__main__":
    main()
