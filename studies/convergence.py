"""Would our number move? Each policy evaluated unchanged under finer physics and other solver or
contact settings, against the finest step as the reference.

    python -m studies.convergence POLICY [POLICY ...] --out DIR [--steps 0.01,0.005,0.0025,0.001,0.0005]
                                  [--variants solver.iterations=4 contact.noslip_iterations=0 ...]

POLICY is a run directory or an exported policy (gait_sweep.policy.export: policy.json or its folder). Each
is evaluated at every physics step of --steps no coarser than its own (its policy rate kept), then at
--variant-step (default: the evaluation's default step) with each --variant applied alone (an env
field: solver.iterations, solver.ls_iterations, contact.noslip_iterations, contact.solref, ...). Every
evaluation runs EPISODES episodes per command (the standstill first, whatever the run's own eval
settings) at 1, 2 and 3 m/s; results are cached in DIR/<policy>/<setting>.json, so a rerun only adds
what is missing. DIR/convergence.csv holds one row per (policy, setting, command): CoT (signed) with
its 95% interval over the episodes that ran 10 s, speed, episodes run, the shift of CoT and speed
against the finest step, and the policy's price (median training iteration, minutes per job);
DIR/convergence.md renders it.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from pathlib import Path

import pandas as pd
import yaml

from analysis.compute.stats import mean_interval
from analysis.render import markdown as md
from gait_sweep.config import Config, ConfigError, EvalConfig
from gait_sweep.policy.export import policy_source
from gait_sweep.run.evaluation import evaluate_checkpoint
from gait_sweep.run.outcome import EvalResult
from gait_sweep.run.rundir import CONFIG, read_eval, write_eval

STEPS = (0.01, 0.005, 0.0025, 0.001, 0.0005)  # s: 100 Hz to 2 kHz
VARIANT_STEP = EvalConfig().physics_timestep  # where the solver and contact variants are measured
EPISODES = 5  # per command, the standstill first, whatever the run's own eval settings
REFERENCE = min(STEPS)


def with_env(cfg: Config, assignment: str) -> Config:
    """cfg with one env field set, e.g. solver.iterations=4 or contact.solref=[0.01,1]."""
    key, _, raw = assignment.partition("=")
    parts = key.split(".")
    if len(parts) != 2 or parts[0] not in ("solver", "contact") or not raw:
        raise ConfigError(f"--variants {assignment}: solver.<field>=<value> or contact.<field>=<value>")
    group = getattr(cfg.env, parts[0])
    if not hasattr(group, parts[1]):
        raise ConfigError(f"--variants {assignment}: env.{parts[0]} has no field {parts[1]!r}")
    value = yaml.safe_load(raw)
    env = dataclasses.replace(cfg.env, **{parts[0]: dataclasses.replace(group, **{parts[1]: value})})
    return dataclasses.replace(cfg, env=env)


def settings(cfg: Config, steps: list[float], variants: list[str],
             variant_step: float = VARIANT_STEP) -> list[tuple[str, Config]]:
    """(name, config) of every evaluation of one policy: each step no coarser than its own, then each
    variant at `variant_step` (the evaluation's default step; its own if that is finer)."""
    own = cfg.env.timestep
    protocol = {"mcap": False, "speeds": None, "num_envs": EPISODES, "standstill_first": True}
    out = []
    for ts in sorted({own, *(s for s in steps if s <= own + 1e-12)}, reverse=True):
        ev = dataclasses.replace(cfg.eval, physics_timestep=ts, **protocol)
        out.append((f"dt={ts:g}", dataclasses.replace(cfg, eval=ev)))
    for v in variants:
        c = with_env(cfg, v)
        ev = dataclasses.replace(c.eval, physics_timestep=min(variant_step, own), **protocol)
        out.append((f"{v} @ dt={min(variant_step, own):g}", dataclasses.replace(c, eval=ev)))
    return out


def slug(setting: str) -> str:
    """A setting as a file name: 'contact.solref=[0.01,1] @ dt=0.001' -> 'contact.solref=0.01,1_at_dt=0.001'."""
    return re.sub(r"[^A-Za-z0-9_.=,-]+", "", setting.replace(" @ ", "_at_"))


def evaluate_cached(cfg: Config, policy: Path, path: Path) -> EvalResult:
    """The policy's evaluation, read from `path` when it is there, else run and written there with the
    policy named relative to `path`'s folder, so a committed record carries no path of this machine."""
    if path.is_file():
        return read_eval(path)
    result = evaluate_checkpoint(cfg, policy)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_eval(path, result)
    return read_eval(path)


def rows_of(name: str, cfg: Config, setting: str, result: EvalResult, it_s: float | None = None) -> list[dict]:
    rows = []
    for c in result.commands:
        full = [r for r in c.runs if not r.aborted]
        iv = mean_interval([r.cot["signed"] for r in full])
        rows.append({"policy": name, "gait": cfg.gait.name, "control": cfg.control.mode,
                     "train_hz": round(1 / cfg.env.timestep), "setting": setting,
                     "eval_hz": round(1 / result.physics_timestep) if result.physics_timestep else None,
                     "vx": c.vx, "episodes": c.episodes, "ran": len(full), "cot": iv.mean, "cot_low": iv.low,
                     "cot_high": iv.high, "speed": sum(r.mean_forward_speed for r in full) / len(full) if full else None,
                     "iteration_s": it_s,
                     "job_min": it_s * cfg.train.max_iterations / 60 if it_s else None})
    return rows


def with_shifts(df: pd.DataFrame) -> pd.DataFrame:
    """Each row's CoT and speed against the same policy's at the finest step, in percent."""
    ref = df.loc[df["setting"] == f"dt={REFERENCE:g}", ["policy", "vx", "cot", "speed"]]
    joined = df.merge(ref, on=["policy", "vx"], how="left", suffixes=("", "_ref"))
    return joined.assign(cot_shift_pct=100 * (joined["cot"] / joined["cot_ref"] - 1),
                         speed_shift_pct=100 * (joined["speed"] / joined["speed_ref"] - 1)).drop(
        columns=["cot_ref", "speed_ref"])


def iteration_seconds(run_dir: Path) -> float | None:
    """The median seconds of one training iteration (collection + update, from TensorBoard): a job's
    price without the stalls of a paused or shared machine."""
    from analysis.load.trainlog import scalars

    s = scalars(run_dir)
    if "Perf/collection_time" not in s or "Perf/learning_time" not in s:
        return None
    return float((s["Perf/collection_time"] + s["Perf/learning_time"]).median())


def render(df: pd.DataFrame) -> str:
    out = [f"CoT (signed; 95% interval over the episodes that ran 10 s) and speed per policy and setting; shifts "
           f"against the same policy at {1 / REFERENCE:g} Hz physics.\n"]
    out += md.head(["policy", "setting", "vx", "ran", "CoT", "shift", "speed", "shift"])
    for r in df.itertuples():
        ci = "" if pd.isna(r.cot_low) else f" [{r.cot_low:.3f}, {r.cot_high:.3f}]"
        cot = "n/d" if pd.isna(r.cot) else f"{r.cot:.3f}{ci}"
        pct = lambda x: "-" if pd.isna(x) else f"{x:+.1f}%"  # noqa: E731
        speed = "-" if pd.isna(r.speed) else f"{r.speed:.3f}"
        out.append(md.row([r.policy, r.setting, f"{r.vx:g}", f"{r.ran}/{r.episodes}", cot, pct(r.cot_shift_pct), speed,
                           pct(r.speed_shift_pct)]))
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m studies.convergence", description=__doc__.split("\n\n")[0])
    ap.add_argument("policies", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--steps", default=",".join(f"{s:g}" for s in STEPS), help="physics steps, s")
    ap.add_argument("--variants", nargs="*", default=[], help="env settings applied one at a time")
    ap.add_argument("--variant-step", type=float, default=VARIANT_STEP, help="the physics step of the variants, s")
    args = ap.parse_args(argv)
    try:
        steps = [float(s) for s in args.steps.split(",")]
        policies = [policy_source(p) for p in args.policies]
        plans = [(name, cfg, policy, settings(cfg, steps, args.variants, args.variant_step))
                 for name, cfg, policy in policies]
        prices = {name: iteration_seconds(src) if (src / CONFIG).is_file() else None
                  for src, (name, _, _) in zip(args.policies, policies)}
    except (ConfigError, ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    rows = []
    for name, cfg, policy, plan in plans:
        for setting, c in plan:
            result = evaluate_cached(c, policy, args.out / name / f"{slug(setting)}.json")
            rows += rows_of(name, cfg, setting, result, prices[name])
            print(f"{name} {setting}: " + ", ".join(f"{r['vx']:g} m/s CoT {r['cot'] if r['cot'] is None else round(r['cot'], 3)}"
                                                   for r in rows[-3:]), flush=True)
    df = with_shifts(pd.DataFrame(rows))
    df.to_csv(args.out / "convergence.csv", index=False)
    (args.out / "convergence.md").write_text(render(df))
    print(f"{args.out / 'convergence.csv'}, {args.out / 'convergence.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
