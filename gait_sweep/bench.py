"""Throughput benchmark, every number measured in this one run, on this machine.

1. raw: mujoco.rollout alone on our model (same N, threads, decimation), constant controls;
2. env: GaitEnv.step (physics + rewards + aborts + resets + observations), random actions;
   printed as the ratio env / raw;
3. train: OnPolicyRunner iterations end to end, env-steps/s with the collect / learn split.

    python -m gait_sweep.bench [--num-envs 1024] [--threads 2] [--steps 50] [--iterations 3] [overrides...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import mujoco
import numpy as np
import torch
from hydra import compose, initialize_config_dir

from gait_sweep.config import Config, register_schemas, validate
from gait_sweep.env import STATE_SPEC, GaitEnv

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")


def compose_config(overrides: list[str]) -> Config:
    register_schemas()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return validate(compose(config_name="config", overrides=overrides))


def bench_raw(env: GaitEnv, steps: int) -> float:
    """Policy steps per second of mujoco.rollout alone, from the env's own model and thread pool."""
    n, dec = env.num_envs, env.cfg.env.decimation
    m = env.model
    state = np.tile(env.template, (n, 1))
    ctrl = np.tile(env._control_from_actions(np.zeros((1, 12))), (n, dec, 1))
    out_s = np.zeros((n, dec, mujoco.mj_stateSize(m, STATE_SPEC)))
    out_d = np.zeros((n, dec, m.nsensordata))
    models = [m] * n
    chunk = max(1, n // (env.nthread * 10))
    t0 = time.perf_counter()
    for _ in range(steps):
        env.rollout.rollout(models, env.datas, state, ctrl, nstep=dec, state=out_s, sensordata=out_d,
                            skip_checks=True, chunk_size=chunk)
        state[:] = out_s[:, -1]
    return n * steps / (time.perf_counter() - t0)


def bench_env(env: GaitEnv, steps: int) -> float:
    gen = torch.Generator().manual_seed(0)
    actions = [0.3 * torch.randn(env.num_envs, 12, generator=gen) for _ in range(8)]
    t0 = time.perf_counter()
    for i in range(steps):
        env.step(actions[i % 8])
    return env.num_envs * steps / (time.perf_counter() - t0)


def bench_train(cfg: Config, iterations: int) -> dict:
    import contextlib
    import io
    import tempfile

    from gait_sweep.train import make_runner

    with tempfile.TemporaryDirectory() as tmp:
        with contextlib.redirect_stdout(io.StringIO()):
            runner, env = make_runner(cfg, Path(tmp))
            runner.learn(1)  # warm-up: allocations, first normaliser update
            logger = runner.logger
            before = (logger.collect_s, logger.learn_s)
            runner.learn(iterations)
        env.close()
    steps = cfg.train.num_envs * cfg.train.num_steps_per_env * iterations
    collect, learn = logger.collect_s - before[0], logger.learn_s - before[1]
    return {"steps_per_s": steps / (collect + learn), "collect_s": collect / iterations,
            "learn_s": learn / iterations}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m gait_sweep.bench", description="throughput benchmark")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=50, help="policy steps for the raw and env measurements")
    ap.add_argument("--iterations", type=int, default=3, help="training iterations measured")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. control=torque")
    args = ap.parse_args(argv)
    cfg = compose_config(args.overrides + [f"train.num_envs={args.num_envs}", f"env.nthread={args.threads}",
                                           f"torch_threads={args.threads}"])
    torch.set_num_threads(args.threads)
    env = GaitEnv(cfg, args.num_envs)
    dec = cfg.env.decimation
    bench_env(env, 5)  # warm-up
    raw = bench_raw(env, args.steps)
    stepped = bench_env(env, args.steps)
    raw2 = bench_raw(env, args.steps)  # again, so drift in machine load shows up
    env.close()
    raw_mean = 0.5 * (raw + raw2)
    print(f"N={args.num_envs} threads={args.threads} decimation={dec} ({cfg.env.timestep * 1e3:g} ms physics)")
    print(f"raw mujoco.rollout : {raw_mean:10.0f} env-steps/s ({raw_mean * dec:10.0f} physics steps/s)"
          f"  [runs: {raw:.0f}, {raw2:.0f}]")
    print(f"GaitEnv.step       : {stepped:10.0f} env-steps/s")
    print(f"env / raw ratio    : {stepped / raw_mean:10.3f}")
    if args.iterations > 0:
        tr = bench_train(cfg, args.iterations)
        per_it = tr["collect_s"] + tr["learn_s"]
        print(f"training end to end: {tr['steps_per_s']:10.0f} env-steps/s; per iteration of "
              f"{cfg.train.num_steps_per_env} x {args.num_envs} steps: collect {tr['collect_s']:.2f} s "
              f"({100 * tr['collect_s'] / per_it:.0f}%), learn {tr['learn_s']:.2f} s "
              f"({100 * tr['learn_s'] / per_it:.0f}%)")


if __name__ == "__main__":
    main()
