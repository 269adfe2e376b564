"""`gait-sweep animate SOURCE OUT [--speed V] [--duration S] [--gait NAME]`: a policy's
episode as an MP4 or a GIF, the way the field's `play --video` does.

SOURCE is a run directory (its chosen checkpoint), an exported policy (gait_sweep.policy.export: its policy.json
or its folder, e.g. a report's policies/<job>/) or an eval.mcap. A policy is first evaluated for one
episode at {V, 0, 0} for S seconds (default 10), logged to a temporary MCAP, then drawn by
analysis.render.animation; a log's episode is drawn as it is (its last S seconds, default 2).

    gait-sweep animate docs/results/convergence/policies/trot_200hz_s0 trot.mp4 --speed 2 --duration 5
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

from analysis.render.animation import CLIP_S, RENDERERS, animate_one, check_output
from gait_sweep.config import ConfigError
from gait_sweep.policy.export import policy_source
from gait_sweep.run.evaluate import apply_gait_override
from gait_sweep.run.evaluation import evaluate_checkpoint
from gait_sweep.run.outcome import OutcomeError
from gait_sweep.run.train import CheckpointError

POLICY_EPISODE_S = 10.0


def episode_log(source: Path, speed: float, duration_s: float, out_dir: Path, gait: str | None = None) -> Path:
    """An eval.mcap holding one episode at `speed` for `duration_s`: `source` itself if it is a log, else
    evaluated for it from a run directory's chosen checkpoint or an exported policy (gait_sweep.policy.export)."""
    source = Path(source)
    if source.suffix == ".mcap":
        return source
    _, cfg, policy = policy_source(source)
    if gait is not None:
        cfg = apply_gait_override(cfg, gait)
    ev = dataclasses.replace(cfg.eval, commands=[[speed, 0.0, 0.0]], speeds=None, num_envs=1, duration_s=duration_s,
                             mcap=True)
    log = Path(out_dir) / "episode.mcap"
    evaluate_checkpoint(dataclasses.replace(cfg, eval=ev), policy, mcap_path=log)
    return log


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="gait-sweep animate", description=__doc__.split("\n\n")[0])
    ap.add_argument("source", type=Path, help="a run directory, an exported policy or an eval.mcap")
    ap.add_argument("out", type=Path, help="OUT.mp4 or OUT.gif")
    ap.add_argument("--speed", type=float, default=1.0, help="forward command, m/s")
    ap.add_argument("--duration", type=float, default=None,
                    help=f"seconds (default: a policy's {POLICY_EPISODE_S:g} s episode, a log's last {CLIP_S:g} s)")
    ap.add_argument("--gait", default=None, help="run the policy on this gait (conf/gait/<name>.yaml)")
    ap.add_argument("--renderer", choices=RENDERERS, default="mujoco")
    args = ap.parse_args(argv)
    check_output(args.out)
    duration = args.duration or (CLIP_S if args.source.suffix == ".mcap" else POLICY_EPISODE_S)
    with tempfile.TemporaryDirectory() as tmp:
        try:
            log = episode_log(args.source, args.speed, duration, Path(tmp), args.gait)
        except (ConfigError, OutcomeError, CheckpointError, FileNotFoundError, ValueError) as exc:
            sys.exit(f"error: {exc}")
        animate_one(log, args.out, args.speed, duration, args.renderer)


if __name__ == "__main__":
    main()
