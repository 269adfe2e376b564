"""How much of each gait does the gait-following prior run by itself? A check before training with it.

    gait-sweep prior-probe [--gaits trot,pace,...] [--flexion 0.3,0.6] [--period 0.3,0.5]
                           [--steps 100] [--envs 4] [--out DIR] [OVERRIDE ...]

For each gait, swing flexion (control.prior.swing_flexion, rad) and reference period (gait.period_s,
s), a torque env under the fading PD prior at full weight, toward the gait's reference motion, is
stepped with a policy of zeros: the prior's motion alone, as training starts. It prints, per cell, the
share of env steps whose contact set was the tracker's desired one (the gait match training logs), the
episodes that ended (aborts and falls) and the mean foot lift of the reference's swing legs over its
stance legs. A cell that already runs its gait without falling is a place for training to start from;
swing flexion 0 is the stance prior, for comparison. DIR/prior_probe.csv and .md keep the table.
Further arguments are Hydra overrides of the env (default: control=torque and its prior).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

from gait_sweep.config import ConfigError, compose_config
from studies import show_and_keep


@dataclass(frozen=True)
class ProbeCell:
    gait: str
    swing_flexion: float
    period_s: float
    gait_match: float  # share of env steps on the desired contact set
    episode_ends: int  # over all envs and steps
    swing_lift_m: float  # mean height of the reference's swing feet over its stance feet


def probe(gait: str, flexion: float, period: float, steps: int, envs: int, overrides: list[str]) -> ProbeCell:
    """One cell: the prior alone at full weight for `steps` policy steps of `envs` envs."""
    from gait_sweep.sim.env import GaitEnv

    try:
        cfg = compose_config(["control=torque", f"gait={gait}", f"gait.period_s={period}",
                              f"control.prior.swing_flexion={flexion}", *overrides])
    except (HydraException, OmegaConfBaseException) as err:  # an unknown gait or override: its first line
        raise ConfigError(f"gait {gait} with overrides {overrides}: {str(err).splitlines()[0]}") from None
    if not cfg.control.prior.enabled:
        raise ConfigError("control.prior: the probe runs the fading prior, which these overrides switch off")
    env = GaitEnv(cfg, num_envs=envs, seed=cfg.seed)
    env.actuation.set_prior_weight(1.0)
    matched, ends, lift = 0.0, 0, []
    zeros = torch.zeros(envs, 12)
    for _ in range(steps):
        up = env.host(~env.gait.reference())
        _, _, done, _ = env.step(zeros)
        z = env.last_record.foot_position[:, :, 2]
        lift.append(np.mean(z[up]) - np.mean(z[~up]) if up.any() and (~up).any() else 0.0)
        matched += float(np.mean(env.host(env.gait_match)))
        ends += int(done.sum())
    env.close()
    return ProbeCell(gait, flexion, period, matched / steps, ends, float(np.mean(lift)))


def floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"a comma-separated list of numbers, got {text!r}") from None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gait-sweep prior-probe", description=__doc__.split("\n\n")[0])
    parser.add_argument("--gaits", default="trot,pace,canter,half_bound,rotary_gallop")
    parser.add_argument("--flexion", type=floats, default=[0.0, 0.3, 0.6], help="rad, control.prior.swing_flexion")
    parser.add_argument("--period", type=floats, default=[0.3, 0.5], help="s, gait.period_s")
    parser.add_argument("--steps", type=int, default=100, help="policy steps per cell")
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--out", type=Path, help="folder for prior_probe.csv and .md")
    args, overrides = parser.parse_known_args(argv)
    if args.steps < 1 or args.envs < 1:
        raise ConfigError(f"--steps and --envs: must be >= 1, got {args.steps} and {args.envs}")
    cells = [probe(g, f, p, args.steps, args.envs, overrides)
             for g in args.gaits.split(",") for f in args.flexion for p in args.period]
    table = pd.DataFrame([asdict(c) for c in cells])
    shown = table.round({"gait_match": 2, "swing_lift_m": 3})
    show_and_keep(table, shown, args.out, "prior_probe")
    return 0


if __name__ == "__main__":
    sys.exit(main())
