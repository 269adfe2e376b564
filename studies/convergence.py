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
DIR/convergence.md renders it, DIR/summary.md condenses it (one line per policy, per variant and per
training step).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis.compute.stats import mean_interval
from analysis.render import markdown as md
from gait_sweep.config import Config, ConfigError, EvalConfig
from gait_sweep.policy.export import policy_source
from gait_sweep.run.evaluation import evaluate_checkpoint
from gait_sweep.run.outcome import EvalResult
from gait_sweep.run.rundir import CONFIG, read_eval, read_json, write_eval, write_json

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


def price(source: Path, cache: Path) -> float | None:
    """A policy's median training iteration: from its run directory when given one (and kept in
    cache/price.json), else from that file, so a committed policy keeps the price its run measured."""
    path = cache / "price.json"
    if (source / CONFIG).is_file() and (it_s := iteration_seconds(source)) is not None:
        cache.mkdir(parents=True, exist_ok=True)
        write_json(path, {"iteration_s": it_s, "run": source.name})
        return it_s
    return read_json(path)["iteration_s"] if path.is_file() else None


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


def hz(timestep: float) -> str:
    f = round(1 / timestep)
    return f"{f / 1000:g} kHz" if f >= 1000 else f"{f} Hz"


def _per_speed(values, fmt) -> str:
    return " / ".join("-" if pd.isna(v) else fmt(v) for v in values)


def _speeds(df: pd.DataFrame) -> tuple[list[float], str]:
    speeds = sorted(df["vx"].unique())
    return speeds, "/".join(f"{v:g}" for v in speeds)


def _step_table(plain: pd.DataFrame, tolerance_pct: float) -> list[str]:
    """One line per policy: its shift against the finest step at each step, then the cells off."""
    speeds, per = _speeds(plain)
    steps = sorted({float(s[3:]) for s in plain["setting"]}, reverse=True)
    coarse = [t for t in steps if t != REFERENCE]
    pct = lambda x: f"{x:+.1f}"  # noqa: E731
    rows = []
    for policy, g in plain.groupby("policy", sort=False):
        at = {t: g[g["setting"] == f"dt={t:g}"].set_index("vx") for t in steps}
        ref, it_s = at[REFERENCE], g["iteration_s"].dropna()
        rows.append([policy, hz(1 / g["train_hz"].iloc[0]),
                     *(_per_speed(at[t]["cot_shift_pct"].reindex(speeds), pct) if len(at[t]) else "·" for t in coarse),
                     _per_speed(ref["cot"].reindex(speeds), lambda x: f"{x:.3f}"),
                     _per_speed(ref["ran"].reindex(speeds), lambda x: f"{x:.0f}"),
                     f"{it_s.iloc[0]:.2f}" if len(it_s) else "-"])
    shifts = {t: plain[plain["setting"] == f"dt={t:g}"] for t in coarse}
    rows.append(["largest |shift|", "", *(f"{shifts[t]['cot_shift_pct'].abs().max():.1f}" for t in coarse), "", "", ""])
    out = [f"CoT shift (%) against the same policy at {hz(REFERENCE)}, at {per} m/s; '·': coarser than its training "
           f"step, '-': no episode ran 10 s.\n",
           *md.table(["policy", "trained at", *map(hz, coarse), f"CoT at {hz(REFERENCE)}", f"ran at {hz(REFERENCE)}",
                      "s per iteration"], rows),
           f"\nCells more than {tolerance_pct:g}% off, per step:"]
    for t, at in shifts.items():
        off = at[at["cot_shift_pct"].abs() > tolerance_pct]
        named = ", ".join(f"{r.policy} at {r.vx:g} m/s ({r.cot_shift_pct:+.1f}%)" for r in off.itertuples())
        out.append(f"- {hz(t)}: {len(off)} of {at['cot_shift_pct'].notna().sum()}"
                   + (f": {named}" if 0 < len(off) <= 3 else ""))
    return out


def _variant_table(variants: pd.DataFrame, plain: pd.DataFrame) -> list[str]:
    """One line per variant: the range over the policies of its shift against the same policy's
    defaults at the variant's own step."""
    speeds, per = _speeds(plain)
    cot = plain.set_index(["policy", "setting", "vx"])["cot"]
    rows = []
    for setting, g in variants.groupby("setting", sort=False):
        name, _, step = setting.partition(" @ ")
        base = np.array([cot.get((r.policy, step, r.vx), np.nan) for r in g.itertuples()], dtype=float)
        by = g.assign(shift=100 * (g["cot"].to_numpy(dtype=float) / base - 1)).groupby("vx")["shift"]
        rows.append([name, hz(float(step[3:])), g["policy"].nunique(),
                     " / ".join(f"{lo:+.1f}..{hi:+.1f}" if pd.notna(lo) else "-"
                                for lo, hi in zip(by.min().reindex(speeds), by.max().reindex(speeds)))])
    return [f"Solver and contact variants: CoT shift (%) against the same policy with the defaults at the same step, "
            f"lowest to highest over the policies, at {per} m/s.\n", *md.table(["variant", "at", "policies", "shift"], rows)]


def _spread(mean: float, lo: float, hi: float, k: int, n: int) -> str:
    """'mean (lo..hi)' over the policies; a policy with no full run at a speed has no CoT there, so a cell
    over fewer than all n says over how many it is."""
    if pd.isna(mean):
        return "-"
    return f"{mean:.3f} ({lo:.3f}..{hi:.3f}{'' if k == n else f'; {k} of {n}'})"


def _training_table(plain: pd.DataFrame) -> list[str]:
    """One line per gait and training step: CoT at the finest step over the policies trained there."""
    speeds, per = _speeds(plain)
    rows = []
    for (gait, train_hz), g in plain[plain["setting"] == f"dt={REFERENCE:g}"].groupby(["gait", "train_hz"]):
        by, n = g.groupby("vx")["cot"], g["policy"].nunique()
        it_s = g.drop_duplicates("policy")["iteration_s"].dropna()
        cells = zip(by.mean().reindex(speeds), by.min().reindex(speeds), by.max().reindex(speeds),
                    by.count().reindex(speeds, fill_value=0))
        rows.append([gait, hz(1 / train_hz), n, " / ".join(_spread(*cell, n) for cell in cells),
                     f"{it_s.median():.2f}" if len(it_s) else "-"])
    return [f"CoT at {hz(REFERENCE)} by training step, mean (lowest..highest) over the policies trained there, "
            f"at {per} m/s.\n",
            *md.table(["gait", "trained at", "policies", "CoT", "s per iteration (median over the priced)"], rows)]


def summary(df: pd.DataFrame, tolerance_pct: float = 3.0) -> str:
    """The study in three tables: each policy's CoT shift at each step against the finest, the solver
    and contact variants against the same policy at their own step, and each training step's CoT at the
    finest step over the policies trained there (their seeds)."""
    is_step = df["setting"].str.startswith("dt=")
    plain, variants = df[is_step], df[~is_step]
    out = _step_table(plain, tolerance_pct) + [""]
    if len(variants):
        out += _variant_table(variants, plain) + [""]
    return "\n".join(out + _training_table(plain)) + "\n"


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
        prices = {name: price(src, args.out / name) for src, (name, _, _) in zip(args.policies, policies)}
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
    (args.out / "summary.md").write_text(summary(df))
    print(f"{args.out / 'convergence.csv'}, {args.out / 'convergence.md'}, {args.out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
