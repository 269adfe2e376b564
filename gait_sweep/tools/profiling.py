"""Where one training iteration's time goes (`gait-sweep bench --profile`).

Collect is split by timing the calls it is made of: MuJoCo's rollout (physics), each stage of
GaitEnv.step around it (the env's own numpy), the policy's act (actor and critic forward, sampling),
and rsl-rl's storage and logger bookkeeping; what no timer covers is the runner loop itself. Learn is
split by operator class from torch.profiler's self times over one PPO update.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import torch

from gait_sweep.config import Config

# the env stages timed inside GaitEnv.step (methods of the env and of its reward table)
ENV_STAGES = ("_advance_trackers", "_signals", "_abort_state", "_log", "_record", "_reset_envs", "_compute_obs")
# torch.profiler operator names -> the learn phase's classes (anything else is "other")
LEARN_CLASSES = {
    "matrix products (mm, addmm)": ("aten::mm", "aten::addmm", "aten::bmm"),
    "activation (elu and its backward)": ("aten::elu", "aten::elu_backward"),
    "mini-batch gather (index)": ("aten::index",),
    "copies and casts": ("aten::copy_", "aten::_to_copy"),
    "reductions (sum, mean, var)": ("aten::sum", "aten::mean", "aten::var"),
}


class _Timers:
    """Wraps named callables of objects so that each call adds its wall time to a named total."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    def wrap(self, obj, attr: str, name: str) -> None:
        fn = getattr(obj, attr)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[name] += time.perf_counter() - t0

        setattr(obj, attr, timed)


def _learn_classes(update) -> dict[str, float]:
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU]) as prof:
        update()
    out: dict[str, float] = defaultdict(float)
    for ev in prof.key_averages():
        cls = next((c for c, names in LEARN_CLASSES.items() if ev.key in names), None)
        if cls is None and ev.key.startswith("Optimizer."):
            cls = "optimizer (Adam, zero_grad)"
        out[cls or "other operators and Python"] += ev.self_cpu_time_total / 1e6
    return dict(out)


def profile_iteration(cfg: Config, iterations: int = 2) -> dict:
    """Per-iteration seconds of each part of collect and learn, averaged over `iterations` after a
    warm-up iteration; learn's classes come from one profiled update on the last rollout."""
    from gait_sweep.run.train import make_runner

    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()):
        runner, env = make_runner(cfg, Path(tmp))
        runner.learn(1, init_at_random_ep_len=True)  # warm-up: allocations, first normaliser update
        timers = _Timers()
        physics_label = f"physics ({env.physics.name})"
        timers.wrap(env.physics, "rollout", physics_label)
        timers.wrap(env, "step", "env.step")
        timers.wrap(env, "physics_step", "physics_step")
        for stage in ENV_STAGES:
            timers.wrap(env, stage, stage)
        timers.wrap(env.rewards, "compute", "rewards")
        timers.wrap(runner.alg, "act", "policy act (actor + critic forward, sampling)")
        timers.wrap(runner.alg, "process_env_step", "rsl-rl storage (process_env_step)")
        timers.wrap(runner.logger, "process_env_step", "rsl-rl logger bookkeeping")
        timers.wrap(runner.alg, "compute_returns", "returns (GAE)")
        timers.wrap(runner.alg, "update", "update")
        logger = runner.logger
        runner.learn(iterations)  # a fresh writer per learn() call: its seconds are this call's
        collect, learn = logger.writer.collect_s / iterations, logger.writer.learn_s / iterations
        s = {k: v / iterations for k, v in timers.seconds.items()}
        # one more rollout, then one profiled update of it
        alg, obs = runner.alg, env.get_observations()
        with torch.inference_mode():
            for _ in range(cfg.train.num_steps_per_env):
                actions = alg.act(obs)
                obs, rewards, dones, extras = env.step(actions)
                alg.process_env_step(obs, rewards, dones, extras)
            alg.compute_returns(obs)
        classes = _learn_classes(alg.update)
        env.close()
    physics = s[physics_label]
    env_parts = {"physics_step around the rollout (eq. 23 energy, blow-up check)": s["physics_step"] - physics}
    # a stage that did not run (the observers' record, without observers) is left out
    seen = [stage for stage in ENV_STAGES if stage in s]
    env_parts.update({f"env {stage.strip('_')}": s[stage] for stage in seen})
    env_parts["env rewards (eq. 4-15)"] = s["rewards"]
    env_parts["env step, the rest"] = s["env.step"] - s["physics_step"] - sum(s[x] for x in seen) - s["rewards"]
    rl = {k: s[k] for k in ("policy act (actor + critic forward, sampling)", "rsl-rl storage (process_env_step)",
                            "rsl-rl logger bookkeeping")}
    collect_parts = {physics_label: physics, **env_parts, **rl}
    collect_parts["runner loop, the rest"] = collect - sum(collect_parts.values())
    scale = s["update"] / sum(classes.values())  # the profiler's own overhead, spread in proportion
    learn_parts = {k: v * scale for k, v in sorted(classes.items(), key=lambda kv: -kv[1])}
    learn_parts["returns and advantages (GAE)"] = s["returns (GAE)"]
    learn_parts["runner, the rest"] = learn - s["update"] - s["returns (GAE)"]
    return {"collect_s": collect, "learn_s": learn, "collect": collect_parts, "learn": learn_parts,
            "steps": cfg.train.num_envs * cfg.train.num_steps_per_env}


def print_profile(p: dict) -> None:
    total = p["collect_s"] + p["learn_s"]
    print(f"one iteration ({p['steps']} env-steps): {total:.3f} s = collect {p['collect_s']:.3f} s + "
          f"learn {p['learn_s']:.3f} s")
    for phase in ("collect", "learn"):
        for name, sec in p[phase].items():
            print(f"  {phase:7s} {name:62s} {1e3 * sec:8.1f} ms  {100 * sec / total:5.1f}%")
