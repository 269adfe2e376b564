"""Throughput benchmark, every number measured in this one run, on this machine.

1. raw: the physics backend alone (mujoco.rollout by default) on our model (same N, threads, decimation),
   replaying the env's own states and controls;
2. env: GaitEnv.step (physics + rewards + aborts + resets + observations), random actions;
   printed as the ratio env / raw;
3. train: OnPolicyRunner iterations end to end, as a real training runs them, env-steps/s with the
   collect / learn split, then the same iterations' states and controls replayed through mujoco.rollout
   alone: printed as the ratio training / raw (and collect / raw);
4. train + MCAP: the same with `log_envs` envs writing every step to an MCAP file (train.log_envs),
   printed as a ratio against plain training, and the logger's own share of the time;
--backend warp: only the physics backends side by side: raw physics, env and training under MuJoCo Warp
   against the mujoco backend at each N of --backend-envs, as the ratio warp / mujoco (on a GPU:
   `gait-sweep bench --backend warp --threads 16 device=cuda`);
--onnx-spinning: a distillation's iterations with its teachers' onnxruntime threads asleep when idle
   against spinning (onnxruntime's default), as a ratio;
--animations MCAP...: a report's animations of these logs, one renderer process per speed against every
   speed at once over one process per CPU, and a log read whole against for its clips alone, as ratios;
--learn-variants: training under each way of computing the PPO update (torch.compile, bfloat16), as a
   ratio against the plain fp32 update; --profile: where one iteration's time goes (gait_sweep.tools.profiling);
5. side by side (--side-by-side K): K trainings at once, first with every job at --threads (what each job
   took before thread counts followed the CPU share), then with each job at its share (CPUs / K), as a
   ratio of the two; this is the case of one more busy process on the machine.

    gait-sweep bench [--num-envs 1024] [--threads 2] [--steps 20] [--rounds 7] [--iterations 3]
                               [--log-envs 1] [--side-by-side 0] [--learn-variants] [--profile] [--onnx-spinning]
                               [--backend warp --backend-envs 1024,4096,16384] [overrides...]
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing as mp
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import torch

from gait_sweep.config import Config, compose_config
from gait_sweep.config.environment import BACKENDS
from gait_sweep.sim.env import GaitEnv
from gait_sweep.sim.robot import STATE_SPEC


def record_env(env: GaitEnv, steps: int, timing: dict | None = None) -> tuple[float, list[tuple[np.ndarray, np.ndarray]]]:
    """GaitEnv.step throughput under random actions; also records each step's start state and ctrl
    (in the env's kind of array, outside the timed step: no observer hook runs inside it). With
    `timing`, its "physics_s" gets the time the steps spent in the physics backend's rollout, so the
    env's own work is measured directly, not as a difference of two rates."""
    gen = torch.Generator().manual_seed(0)
    actions = [0.3 * torch.randn(env.num_envs, 12, generator=gen).to(env.device) for _ in range(8)]
    record = []
    t_env = t_physics = 0.0
    rollout = env.physics.rollout

    def timed(*args) -> None:
        nonlocal t_physics
        _sync(env)
        t0 = time.perf_counter()
        rollout(*args)
        _sync(env)
        t_physics += time.perf_counter() - t0

    env.physics.rollout = timed
    try:
        for i in range(steps):
            start = env.arrays.copy(env.state)
            _sync(env)
            t0 = time.perf_counter()
            env.step(actions[i % 8])
            _sync(env)
            t_env += time.perf_counter() - t0
            record.append((start, env.arrays.asarray(env.last_record.ctrl)))  # the torques or targets held
    finally:
        env.physics.rollout = rollout
    if timing is not None:
        timing["physics_s"] = t_physics
        timing["env_s"] = t_env
    return env.num_envs * steps / t_env, record


def _sync(env: GaitEnv) -> None:
    """Wait for the env's device (a CUDA device runs asynchronously; timers must not stop early)."""
    if env.arrays.is_torch and env.arrays.device.type == "cuda":
        torch.cuda.synchronize(env.arrays.device)


def bench_raw(env: GaitEnv, record: list[tuple[np.ndarray, np.ndarray]]) -> float:
    """The env's physics backend alone (mujoco.rollout by default), replaying the env's recorded states
    and controls: the same physics work on the same model, N and thread pool, with nothing of ours
    around it."""
    n, dec, a = env.num_envs, env.cfg.env.decimation, env.arrays
    m = env.model
    out_s = a.zeros((n, dec, mujoco.mj_stateSize(m, STATE_SPEC)))
    out_d = a.zeros((n, dec, m.nsensordata))
    ctrl = a.zeros((n, dec, m.nu))
    elapsed = 0.0
    for state, c in record:
        ctrl[:] = c[:, None, :]
        _sync(env)
        t0 = time.perf_counter()
        env.physics.rollout(state, ctrl, out_s, out_d)
        _sync(env)
        elapsed += time.perf_counter() - t0
    return n * len(record) / elapsed


def bench_train(cfg: Config, iterations: int, log_envs: int = 0, warmed: Callable[[], None] | None = None,
                replay: bool = False, onnx_spinning: bool = False) -> dict:
    """Training iterations end to end, as `gait_sweep.run.train` runs them (episode lengths randomised at the
    start, the same runner and logger), after one warm-up iteration; the figure is the one the training
    line prints, env-steps over collect + learn. With log_envs, that many envs write every step to an
    MCAP file (as `train.log_envs` does in a real run) and the logger's own time is measured too.
    `warmed` is called after the warm-up iteration (side-by-side jobs wait there for each other). With
    replay, the start state and controls of every measured step are kept and then replayed through
    mujoco.rollout alone ("raw_steps_per_s"): the same physics work the training did. With onnx_spinning,
    a distillation's teachers run with onnxruntime's idle threads spinning (its default)."""
    import contextlib
    import io
    import tempfile

    from gait_sweep.logs.mcap_log import McapLog
    from gait_sweep.logs.steplog import StepLogger
    from gait_sweep.run.train import make_runner

    record: list[tuple[np.ndarray, np.ndarray]] = []
    with tempfile.TemporaryDirectory() as tmp:
        with contextlib.redirect_stdout(io.StringIO()):
            runner, env = make_runner(cfg, Path(tmp), distill=cfg.train.distilling)
            if onnx_spinning:
                runner.alg.teacher.open_sessions(spinning=True)
            log = McapLog(Path(tmp) / "train.mcap") if log_envs else None
            steplog = StepLogger(env, log, np.arange(log_envs)) if log_envs else None
            runner.learn(1, init_at_random_ep_len=True)  # warm-up: allocations, first normaliser update
            if warmed is not None:
                warmed()
            if replay:
                _keep_physics_inputs(env, record)
            logger = runner.logger
            before = steplog.seconds if steplog else 0.0
            runner.learn(iterations)
            if log is not None:
                log.close()
        raw = bench_raw(env, record) if replay else None
        env.close()
    steps = cfg.train.num_envs * cfg.train.num_steps_per_env * iterations
    collect, learn = logger.writer.collect_s, logger.writer.learn_s  # this learn() call's writer
    logging = (steplog.seconds - before) if steplog else 0.0
    out = {"steps_per_s": steps / (collect + learn), "collect_s": collect / iterations,
           "learn_s": learn / iterations, "logging_s": logging / iterations}
    if raw is not None:
        out["raw_steps_per_s"] = raw
    return out


def _keep_physics_inputs(env: GaitEnv, record: list) -> None:
    """Keep each step's start state and held control (for bench_raw); costs one state copy a step."""
    step = env.step

    def kept(actions):
        start = env.arrays.copy(env.state)
        out = step(actions)
        record.append((start, env.arrays.asarray(env.last_record.ctrl)))
        return out

    env.step = kept


def _side_job(cfg: Config, iterations: int, barrier, results) -> None:
    torch.set_num_threads(cfg.torch_threads)
    results.put(bench_train(cfg, iterations, warmed=barrier.wait))


def bench_side_by_side(cfg: Config, jobs: int, iterations: int) -> dict:
    """`jobs` trainings of `cfg` at once, in fresh processes that start measuring together; the mean
    per-iteration collect and learn seconds over the jobs."""
    ctx = mp.get_context("spawn")  # a fresh interpreter per job: torch's thread pool is set once
    barrier, results = ctx.Barrier(jobs), ctx.Queue()
    procs = [ctx.Process(target=_side_job, args=(cfg, iterations, barrier, results)) for _ in range(jobs)]
    for p in procs:
        p.start()
    out = [results.get() for _ in procs]
    for p in procs:
        p.join()
    return {k: float(np.mean([r[k] for r in out])) for k in ("collect_s", "learn_s")}


def print_side_by_side(cfg: Config, jobs: int, threads: int, iterations: int) -> None:
    from gait_sweep.run.resources import cpu_share

    share = cpu_share(jobs)
    rows = []
    for t in (threads, share):
        c = dataclasses.replace(cfg, torch_threads=t, env=dataclasses.replace(cfg.env, nthread=t))
        rows.append((t, bench_side_by_side(c, jobs, iterations)))
    for t, r in rows:
        print(f"{jobs} jobs side by side, {t} thread(s) each (torch and rollout pool): per iteration collect "
              f"{r['collect_s']:.2f} s, learn {r['learn_s']:.2f} s, total {r['collect_s'] + r['learn_s']:.2f} s")
    (_, old), (_, new) = rows
    print(f"side by side, speed-up of the CPU share ({share} thread(s)) over {threads} each: "
          f"{(old['collect_s'] + old['learn_s']) / (new['collect_s'] + new['learn_s']):.2f}x "
          f"(learn {old['learn_s'] / new['learn_s']:.2f}x, collect {old['collect_s'] / new['collect_s']:.2f}x)")


# how the PPO update may be computed (gait_sweep.config.PPOConfig); each changes the rounding, so a
# recipe change to measure on learning quality before it becomes a default
LEARN_VARIANTS = {
    "torch.compile": ["ppo.compile_mode=default"],
    "bfloat16": ["ppo.mixed_precision=true"],
    "bfloat16 + torch.compile": ["ppo.mixed_precision=true", "ppo.compile_mode=default"],
}


def print_learn_variants(overrides: list[str], iterations: int) -> None:
    """Training under each LEARN_VARIANTS setting, the plain setting measured before and after them
    (the ratio's baseline is the mean of both, so a drift in the machine's speed hits both sides)."""
    cfg = compose_config(overrides)
    base = [bench_train(cfg, iterations)]
    rows = {name: bench_train(compose_config(overrides + extra), iterations) for name, extra in LEARN_VARIANTS.items()}
    base.append(bench_train(cfg, iterations))
    b_learn = float(np.mean([r["learn_s"] for r in base]))
    b_rate = float(np.mean([r["steps_per_s"] for r in base]))
    print(f"learn variants ({iterations} iterations each; torch.compile's first-call compile is in the warm-up):")
    print(f"  {'fp32 eager (the default)':26s} learn {b_learn:.3f} s/iteration, training {b_rate:8.0f} env-steps/s")
    for name, r in rows.items():
        print(f"  {name:26s} learn {r['learn_s']:.3f} s/iteration ({b_learn / r['learn_s']:.2f}x), training "
              f"{r['steps_per_s']:8.0f} env-steps/s ({r['steps_per_s'] / b_rate:.2f}x)")


def print_onnx_spinning(cfg: Config, iterations: int, rounds: int = 2) -> None:
    """A distillation's iterations with its teachers' idle onnxruntime threads asleep (ours) and spinning
    (onnxruntime's default), alternated `rounds` times; the ratio of the medians."""
    if not cfg.train.distilling:
        raise SystemExit("gait-sweep bench --onnx-spinning: a distillation's config, e.g. train=distill "
                         "gait=all \"gait.gaits=[trot,pace]\" \"train.distill.teachers=[A,B]\"")
    runs = {False: [], True: []}
    for _ in range(rounds):
        for spinning in (False, True):
            runs[spinning].append(bench_train(cfg, iterations, onnx_spinning=spinning))

    def median(spinning: bool, key: str) -> float:
        return float(np.median([r[key] for r in runs[spinning]]))

    rate, collect = median(False, "steps_per_s"), median(False, "collect_s")
    base, base_collect = median(True, "steps_per_s"), median(True, "collect_s")
    print(f"distillation, {len(cfg.train.distill.teachers)} teachers on {cfg.torch_threads} thread(s) "
          f"(medians of {rounds} alternated runs of {iterations} iterations):")
    print(f"  onnxruntime threads spinning (its default): {base:8.0f} env-steps/s, collect {base_collect:.2f} s/iteration")
    print(f"  asleep when idle (ours)                   : {rate:8.0f} env-steps/s, collect {collect:.2f} s/iteration")
    print(f"  speed-up: {rate / base:.2f}x (collect {base_collect / collect:.2f}x)")


def print_env_raw(cfg: Config, num_envs: int, threads: int, steps: int, rounds: int) -> None:
    """Measurements 1 and 2, and their ratio."""
    env = GaitEnv(cfg, num_envs)
    dec = cfg.env.decimation
    record_env(env, 5)  # warm-up
    # Rounds of env then raw, back to back: a shared machine's load drifts by tens of percent over
    # seconds, so each round's ratio compares like with like and the median ignores the outliers.
    results = []
    for _ in range(rounds):
        stepped, record = record_env(env, steps)
        results.append((stepped, bench_raw(env, record)))
    env.close()
    stepped_all, raw_all = np.array(results).T
    ratios = stepped_all / raw_all
    raw_med = float(np.median(raw_all))
    print(f"N={num_envs} threads={threads} decimation={dec} ({cfg.env.timestep * 1e3:g} ms physics)"
          f", {rounds} rounds of {steps} policy steps")
    print(f"raw physics        : {raw_med:10.0f} env-steps/s ({raw_med * dec:10.0f} physics steps/s, "
          f"{env.physics.name})"
          f"  [rounds: {raw_all.min():.0f}-{raw_all.max():.0f}]")
    print(f"GaitEnv.step       : {float(np.median(stepped_all)):10.0f} env-steps/s"
          f"  [rounds: {stepped_all.min():.0f}-{stepped_all.max():.0f}]")
    print(f"env / raw ratio    : {float(np.median(ratios)):10.3f}  (median of rounds;"
          f" range {ratios.min():.3f}-{ratios.max():.3f})")


def bench_backend(overrides: list[str], backend: str, num_envs: int, steps: int, iterations: int) -> dict:
    """One backend at one N: its raw physics (replaying the env's own states and controls), the env and
    (iterations > 0) training end to end, in env-steps/s; warm-up first (Warp's kernel loads, the
    CUDA graph's capture)."""
    cfg = compose_config(overrides + [f"env.backend={backend}", f"train.num_envs={num_envs}"])
    env = GaitEnv(cfg, num_envs, device=cfg.device)
    record_env(env, 3)
    timing: dict = {}
    stepped, record = record_env(env, steps, timing)
    out = {"raw": bench_raw(env, record), "env": stepped}
    # the env's own work per step (observations, rewards, aborts, trackers, energy), timed around the
    # physics inside the same steps
    out["env_work_s"] = (timing["env_s"] - timing["physics_s"]) / steps
    env.close()
    if iterations > 0:
        out["train"] = bench_train(cfg, iterations)["steps_per_s"]
    return out


def print_backends(overrides: list[str], backend: str, sizes: list[int], steps: int, iterations: int) -> None:
    """The chosen backend against the mujoco backend, both measured here and now, at each N."""
    device = compose_config(overrides).device
    print(f"backend {backend} against mujoco (device={device}; env-steps/s; {steps} policy steps, "
          f"{iterations} training iterations)")
    print(f"{'N':>7s} {'part':6s} {'mujoco':>12s} {backend:>12s} {'ratio':>8s}")
    for n in sizes:
        base = bench_backend(overrides, "mujoco", n, steps, iterations)
        other = bench_backend(overrides, backend, n, steps, iterations)
        for part in ("raw", "env", "train"):
            if part in base:
                print(f"{n:7d} {part:6s} {base[part]:12.0f} {other[part]:12.0f} {other[part] / base[part]:7.2f}x",
                      flush=True)
        # the env's own work per step (on the host with mujoco, on the backend's device with warp): it caps
        # the env's rate even with free physics
        for name, r in (("mujoco", base), (backend, other)):
            w = r["env_work_s"]
            print(f"{n:7d} env work outside the physics ({name}): {1e3 * w:.1f} ms a step, so at most "
                  f"{n / w:.0f} env-steps/s whatever the physics", flush=True)


def print_training(cfg, num_envs: int, iterations: int, log_envs: int) -> None:
    """Training end to end against the raw physics of its own iterations, and with an MCAP log."""
    tr = bench_train(cfg, iterations, replay=True)
    per_it = tr["collect_s"] + tr["learn_s"]
    print(f"training end to end: {tr['steps_per_s']:10.0f} env-steps/s; per iteration of "
          f"{cfg.train.num_steps_per_env} x {num_envs} steps: collect {tr['collect_s']:.2f} s "
          f"({100 * tr['collect_s'] / per_it:.0f}%), learn {tr['learn_s']:.2f} s "
          f"({100 * tr['learn_s'] / per_it:.0f}%)")
    print(f"raw, training's own: {tr['raw_steps_per_s']:10.0f} env-steps/s ({cfg.env.backend} backend replaying the "
          f"states and controls of the measured iterations)")
    collect_rate = cfg.train.num_envs * cfg.train.num_steps_per_env / tr["collect_s"]
    print(f"training / raw     : {tr['steps_per_s'] / tr['raw_steps_per_s']:10.3f}  (the same physics work;"
          f" collect alone / raw {collect_rate / tr['raw_steps_per_s']:.3f})")
    if log_envs > 0:
        # alternate plain and logged runs so that load drift hits both alike
        plain, logged = [tr], []
        for _ in range(2):
            logged.append(bench_train(cfg, iterations, log_envs))
            plain.append(bench_train(cfg, iterations))
        p = float(np.median([r["steps_per_s"] for r in plain]))
        q = float(np.median([r["steps_per_s"] for r in logged]))
        share = float(np.median([r["logging_s"] / (r["collect_s"] + r["learn_s"]) for r in logged]))
        print(f"training + MCAP log: {q:10.0f} env-steps/s with {log_envs} env logged, "
              f"{p:.0f} without (medians of 3 alternated runs): ratio {q / p:.3f}; the logger's own "
              f"time is {100 * share:.1f}% of each iteration")


def print_animations(mcaps: list[Path], workers: int | None) -> None:
    """A report's animations of these evaluation logs at 1, 2 and 3 m/s: one renderer process per speed
    (how a report called the renderer before, each log now read for its clips) against one call for every
    speed over `workers` processes (animate_all's default: one per CPU), and a log read whole (as each
    clip read it before) against read for its clips alone, each as a ratio."""
    import tempfile

    from analysis.render.animation import animate_all, read_for_clips
    from analysis.report import ANIMATION_SPEEDS
    from gait_sweep.logs.mcap_log import read_mcap

    t0 = time.perf_counter()
    for m in mcaps:
        read_mcap(m)
    whole = time.perf_counter() - t0
    t0 = time.perf_counter()
    for m in mcaps:
        read_for_clips(m, [(v, None) for v in ANIMATION_SPEEDS])
    clip = time.perf_counter() - t0
    print(f"read {len(mcaps)} logs: whole {whole:.1f} s, for their clips {clip:.1f} s: ratio {whole / clip:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        items = [(m, Path(tmp) / f"{k}_{v:g}.mp4", None, v) for v in ANIMATION_SPEEDS for k, m in enumerate(mcaps)]
        t0 = time.perf_counter()
        for v in ANIMATION_SPEEDS:
            animate_all([it for it in items if it[3] == v], workers=1)
        per_speed = time.perf_counter() - t0
        t0 = time.perf_counter()
        done = animate_all(items, workers=workers)
        at_once = time.perf_counter() - t0
    drawn = sorted({a.renderer for a in done.values()})
    print(f"{len(items)} clips ({', '.join(drawn)}): one renderer process per speed {per_speed:.1f} s, every speed "
          f"at once over {workers or 'one process per CPU'} {at_once:.1f} s: ratio {per_speed / at_once:.2f}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="gait-sweep bench", description="throughput benchmark")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--steps", type=int, default=20, help="policy steps per round, for the env and raw measurements")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved env/raw rounds; the ratio is their median")
    ap.add_argument("--iterations", type=int, default=3, help="training iterations measured")
    ap.add_argument("--log-envs", type=int, default=1, help="envs logged to MCAP in the logging comparison (0: skip)")
    ap.add_argument("--side-by-side", type=int, default=0, metavar="K",
                    help="also run K trainings at once, at --threads each and at their CPU share (0: skip)")
    ap.add_argument("--learn-variants", action="store_true",
                    help="also train under each LEARN_VARIANTS setting, as a ratio against the plain one")
    ap.add_argument("--profile", action="store_true", help="also print where one iteration's time goes")
    ap.add_argument("--onnx-spinning", action="store_true",
                    help="only a distillation's iterations with its teachers' onnxruntime threads asleep when idle "
                         "(ours) against spinning (onnxruntime's default); overrides: a train=distill config")
    ap.add_argument("--backend", choices=[b for b in BACKENDS if b != "mujoco"],
                    help="only compare this physics backend with mujoco: raw physics, env and training at each "
                         "--backend-envs N (on a GPU: device=cuda, and --threads = the CPU cores for mujoco's pool)")
    ap.add_argument("--backend-envs", default="1024,4096,16384", help="the N of the backend comparison")
    ap.add_argument("--animations", type=Path, nargs="+", metavar="MCAP",
                    help="only a report's animations of these eval.mcap logs: per speed against all at once")
    ap.add_argument("--workers", type=int, default=None, help="--animations: renderer processes (default: one per CPU)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. control=torque")
    args = ap.parse_args(argv)
    if args.animations:
        print_animations(args.animations, args.workers)
        return
    overrides = args.overrides + [f"train.num_envs={args.num_envs}", f"env.nthread={args.threads}",
                                  f"torch_threads={args.threads}"]
    cfg = compose_config(overrides)
    torch.set_num_threads(args.threads)
    if args.onnx_spinning:
        print_onnx_spinning(cfg, max(args.iterations, 1))
        return
    if args.backend:
        sizes = [int(s) for s in args.backend_envs.split(",")]
        print_backends(overrides, args.backend, sizes, args.steps, args.iterations)
        return
    if args.rounds > 0:
        print_env_raw(cfg, args.num_envs, args.threads, args.steps, args.rounds)
    if args.iterations > 0:
        print_training(cfg, args.num_envs, args.iterations, args.log_envs)
    if args.learn_variants:
        print_learn_variants(overrides, args.iterations or 3)
    if args.profile:
        from gait_sweep.tools.profiling import print_profile, profile_iteration

        print_profile(profile_iteration(cfg, max(args.iterations, 1)))
    if args.side_by_side > 0:
        print_side_by_side(cfg, args.side_by_side, args.threads, max(args.iterations, 1))


if __name__ == "__main__":
    main()
