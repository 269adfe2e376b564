"""What would the gait-error factor make of a policy's own gait? A check of reward.constants.gait_error_form.

    gait-sweep gait-error-probe POLICY... [--sigma 0.25] [--duration S] [--out DIR]

Each exported policy (its folder, its policy.json, or every one in a folder such as a report's
policies/) runs its evaluation
(eval.grid, eval.num_envs episodes per command, its eval.physics_timestep and aborts) and every policy
step an episode is alive is sorted by its contact set against the gait tracker's: on the desired set,
on its overlap with the next set (their union), on the flight between them (their intersection), or
other. Beside the shares, the mean of reward.constants.gait_error_sigma's factor over those steps in
each form, "set" and "transition" (gait_sweep.mdp.rewards.gait_error_factor): how much of its pay a
policy running this gait would keep under each. DIR/gait_error_probe.csv and .md keep the table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from gait_sweep.config import ConfigError
from gait_sweep.mdp.rewards import RewardConstants, Signals, gait_error_factor
from gait_sweep.sim.records import StepRecord
from studies import show_and_keep, sidecars_of

FORMS = ("set", "transition")
CLASSES = ("on_set", "overlap", "flight", "other")


def contact_classes(s: Signals) -> np.ndarray:
    """(N,) index into CLASSES of each env's contact set this step: the desired set first, then its
    overlap and its flight toward the next set (a set that is several of these counts as the first)."""
    on = [np.all(s.contact == target, axis=1) for target in
          (s.gait_desired, s.gait_desired | s.gait_next, s.gait_desired & s.gait_next)]
    return np.select(on, [0, 1, 2], default=3)


class _Tally:
    """Per env, over the steps its episode is alive: steps per contact class and the sum of the factor
    in each form (a GaitEnv step hook)."""

    def __init__(self, n: int, sigma: float):
        self.alive = np.ones(n, dtype=bool)
        self.steps = np.zeros((n, len(CLASSES)))
        self.factor = np.zeros((n, len(FORMS)))
        self.constants = [RewardConstants(gait_error_sigma=sigma, gait_error_form=f) for f in FORMS]

    def on_step(self, rec: StepRecord) -> None:
        a = self.alive
        self.steps[a, contact_classes(rec.signals)[a]] += 1
        for j, k in enumerate(self.constants):
            self.factor[a, j] += gait_error_factor(rec.signals, k)[a]
        self.alive = a & ~rec.ended


def probe(sidecar: Path, sigma: float, duration: float | None) -> list[dict]:
    """One row per eval command of the exported policy whose sidecar is `sidecar`."""
    from gait_sweep.policy.export import load_exported
    from gait_sweep.run.evaluation import grid_env

    cfg, onnx = load_exported(sidecar)
    if not cfg.gait.sequence or cfg.gait.is_set:
        raise ConfigError(f"{sidecar}: gait: the probe takes a policy of one reference gait, this one runs "
                          f"{cfg.gait.name!r}")
    duration = cfg.eval.duration_s if duration is None else duration
    env, policy, cfg, grid, _ = grid_env(cfg, onnx, duration)  # the evaluation's episodes, standstill first
    per = cfg.eval.num_envs
    tally = _Tally(env.num_envs, sigma)
    env.add_step_hook(tally.on_step)
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(int(round(duration / env.dt))):
            obs, _, _, _ = env.step(policy(obs))
    env.close()
    rows = []
    for c, cmd in enumerate(grid):
        ids = slice(c * per, (c + 1) * per)
        total = tally.steps[ids].sum()
        row = {"policy": f"{sidecar.parent.parent.name}/{sidecar.parent.name}", "gait": cfg.gait.name,
               "vx": float(cmd[0]), "steps": int(total)}
        row.update({name: tally.steps[ids, i].sum() / total for i, name in enumerate(CLASSES)})
        row.update({f"factor_{f}": tally.factor[ids, j].sum() / total for j, f in enumerate(FORMS)})
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gait-sweep gait-error-probe", description=__doc__.split("\n\n")[0])
    parser.add_argument("policies", nargs="+", type=Path, help="exported policies (folders or policy.json)")
    parser.add_argument("--sigma", type=float, default=0.25, help="reward.constants.gait_error_sigma")
    parser.add_argument("--duration", type=float, help="s per episode (default: the policy's eval.duration_s)")
    parser.add_argument("--out", type=Path, help="folder for gait_error_probe.csv and .md")
    args = parser.parse_args(argv)
    if args.sigma <= 0 or (args.duration is not None and args.duration <= 0):
        raise ConfigError(f"--sigma and --duration: must be > 0, got {args.sigma} and {args.duration}")
    sidecars = sidecars_of(args.policies)
    rows = [row for p in sidecars for row in sorted(probe(p, args.sigma, args.duration), key=lambda r: r["vx"])]
    table = pd.DataFrame(rows)
    shown = table.round({c: 2 for c in (*CLASSES, *(f"factor_{f}" for f in FORMS))})
    show_and_keep(table, shown, args.out, "gait_error_probe")
    return 0


if __name__ == "__main__":
    sys.exit(main())
