"""Which experts does a mixture-of-experts policy use for each gait? A check of ppo.actor_experts.

    gait-sweep gate-use POLICY... [--duration S] [--out DIR]

Each exported mixture policy (its folder, its policy.json, or every one in a folder such as a report's
policies/) runs its evaluation: every gait it was trained on, pinned, at every eval command, with
eval.num_envs episodes each (the standstill start first) at its eval.physics_timestep and aborts. The
actor is rebuilt from policy.onnx's weights and, at every policy step an episode is alive, its gate's
softmax over the experts is read. Per gait and command: each expert's mean weight (w0, w1, ...) and the
share of steps on which it weighs most (top0, top1, ...). A gait routed to experts of its own has a
large top share where the other gaits have a small one. DIR/gate_use.csv and .md keep the table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from gait_sweep.config import ConfigError
from studies import show_and_keep, sidecars_of


def _actor(cfg, sidecar: Path, onnx: Path):
    """The exported policy's actor as a torch MixtureModel, its weights and normaliser from the files."""
    from gait_sweep.run.job import config_hash
    from gait_sweep.run.train import make_runner
    from gait_sweep.run.warmstart import InitPolicy, graph_actor, start_actor

    runner, env = make_runner(cfg, run_dir=None, num_envs=1)
    env.close()
    actor = runner.alg.get_policy()
    weights, mean, std = graph_actor("gate-use", sidecar, onnx)
    start_actor(actor, InitPolicy(sidecar, onnx, config_hash(cfg), weights, mean, std, samples=1))
    return actor.eval()


def gate_use(sidecar: Path, duration: float | None) -> list[dict]:
    """One row per (gait, eval command) of the exported mixture policy whose sidecar is `sidecar`."""
    from gait_sweep.policy.export import load_exported
    from gait_sweep.run.evaluation import grid_env

    cfg, onnx = load_exported(sidecar)
    k = cfg.ppo.actor_experts
    if k < 2:
        raise ConfigError(f"{sidecar}: ppo.actor_experts: {k}, one MLP; gate-use reads a mixture's gate")
    duration = cfg.eval.duration_s if duration is None else duration
    actor = _actor(cfg, sidecar, onnx)
    env, _, _, commands, gait_of = grid_env(cfg, onnx, duration)
    gaits, per = [g or cfg.gait.name for g in gait_of], cfg.eval.num_envs
    alive = np.ones(env.num_envs, dtype=bool)
    weight, top, steps = np.zeros((env.num_envs, k)), np.zeros((env.num_envs, k)), np.zeros(env.num_envs)
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(int(round(duration / env.dt))):
            w = actor.mlp.weights(actor.get_latent(obs)).numpy()
            weight[alive] += w[alive]
            top[alive, np.argmax(w[alive], axis=1)] += 1
            steps += alive
            obs, _, dones, _ = env.step(actor(obs))
            alive &= ~dones.numpy().astype(bool)
            if not alive.any():
                break
    env.close()
    rows = []
    for c, cmd in enumerate(commands):
        ids = slice(c * per, (c + 1) * per)
        n = max(steps[ids].sum(), 1.0)
        row = {"policy": f"{sidecar.parent.parent.name}/{sidecar.parent.name}", "gait": gaits[c],
               "vx": float(cmd[0]), "steps": int(steps[ids].sum())}
        row.update({f"w{j}": weight[ids, j].sum() / n for j in range(k)})
        row.update({f"top{j}": top[ids, j].sum() / n for j in range(k)})
        rows.append(row)
    return sorted(rows, key=lambda r: (gaits.index(r["gait"]), r["vx"]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gait-sweep gate-use", description=__doc__.split("\n\n")[0])
    parser.add_argument("policies", nargs="+", type=Path, help="exported policies (folders or policy.json)")
    parser.add_argument("--duration", type=float, help="s per episode (default: the policy's eval.duration_s)")
    parser.add_argument("--out", type=Path, help="folder for gate_use.csv and .md")
    args = parser.parse_args(argv)
    if args.duration is not None and args.duration <= 0:
        raise ConfigError(f"--duration: must be > 0, got {args.duration}")
    sidecars = sidecars_of(args.policies)
    table = pd.DataFrame([row for p in sidecars for row in gate_use(p, args.duration)])
    shown = table.round({c: 2 for c in table.filter(regex=r"^(w|top)\d+$").columns})
    show_and_keep(table, shown, args.out, "gate_use")
    return 0


if __name__ == "__main__":
    sys.exit(main())
