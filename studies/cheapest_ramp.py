"""The cheapest gait at each speed, run as one episode: does choosing the gait by speed save energy?

    gait-sweep cheapest-ramp SOURCE --curves speed_curves.csv --out DIR [--from 0.5] [--to 3] [--duration 20]
                             [--setting MODE,ACTION]

SOURCE is a policy that runs several gaits (a gait set's run directory or exported policy, `gait=all` or
a distilled one). --curves is a speed sweep's CoT-speed table (analysis.compute.speedcurve's
speed_curves.csv, of this policy for the answer to be about it); its rows of --setting (default: the
policy's constraints and action space) and of the policy's gaits give the cheapest gait at each swept
speed (ties within one standard error go to the cheaper mean), and the bands between them switch
midway between swept speeds. The forward command then ramps from --from to --to m/s over --duration s,
once with the gait of each band (gait_sweep.run.schedule) and once with each of the policy's gaits
throughout. DIR/ramp.json holds every run, DIR/ramp.md their whole-run CoT, and DIR/ramp.png the
ramp: the speed, the gait commanded and the gait the footfalls name, and the CoT along it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.compute.speedcurve import cheapest
from analysis.compute.stats import mean_interval
from analysis.render import markdown as md
from gait_sweep.config import ConfigError
from gait_sweep.run.schedule import Entry, Schedule, ScheduleResult, run_schedule


def bands(curve: pd.DataFrame, gaits: list[str]) -> list[tuple[float, str]]:
    """(lowest speed, gait) of each band of swept speeds sharing their cheapest gait among `gaits`; a band
    starts midway between its first swept speed and the one below (the first band at 0)."""
    best, _ = cheapest(curve[curve["gait"].isin(gaits)])
    if best.empty:
        raise ConfigError(f"--curves: no usable point of the gaits {', '.join(gaits)} (a defined CoT, the "
                          "gait it is labelled, the commanded speed)")
    best = best.sort_values("vx_cmd")
    out: list[tuple[float, str]] = []
    prev_v = None
    for v, g in zip(best["vx_cmd"], best["cheapest"]):
        if not out:
            out.append((0.0, g))
        elif g != out[-1][1]:
            out.append(((prev_v + v) / 2, g))
        prev_v = v
    return out


def ramp_schedule(band_list: list[tuple[float, str]], lo: float, hi: float, duration_s: float) -> Schedule:
    """The ramp lo -> hi over duration_s, an entry wherever it enters a band (its gait from there)."""
    if not 0 < lo < hi:
        raise ConfigError(f"--from {lo:g} --to {hi:g}: a ramp up from a positive speed")
    t_of = lambda v: duration_s * (v - lo) / (hi - lo)  # noqa: E731
    edges = [(v, g) for v, g in band_list if lo < v < hi]
    first = [g for v, g in band_list if v <= lo][-1]
    starts = [(lo, first)] + edges
    ends = [v for v, _ in edges] + [hi]
    entries = tuple(Entry(round(t_of(v), 6), g, v, end) for (v, g), end in zip(starts, ends))
    return Schedule(entries, float(duration_s))


def single_gait(gait: str, lo: float, hi: float, duration_s: float) -> Schedule:
    return Schedule((Entry(0.0, gait, lo, hi),), float(duration_s))


def summary(name: str, r: ScheduleResult) -> dict:
    energy = r.cot_energy
    full = [c for c, t in zip(r.cot[energy], r.time_s) if c is not None and t >= r.duration_s - 1e-6]
    iv = mean_interval(full)
    return {"run": name, "schedule": r.schedule, "ran": len(full), "episodes": r.episodes, "cot": iv.mean,
            "cot_low": iv.low, "cot_high": iv.high, "distance_m": float(np.mean(r.distance_m))}


def render(rows: list[dict], energy: str) -> str:
    best_single = min((r for r in rows if r["run"] != "cheapest" and r["cot"] is not None), key=lambda r: r["cot"],
                      default=None)
    out = [f"Whole-run CoT ({energy}; mean and 95% interval over the episodes that ran the whole ramp).\n"]
    out += md.head(["run", "schedule", "ran", "CoT", "against the best single gait", "distance"])
    for r in rows:
        cot = "n/d" if r["cot"] is None else f"{r['cot']:.3f}" + (
            "" if r["cot_low"] is None or np.isnan(r["cot_low"]) else f" [{r['cot_low']:.3f}, {r['cot_high']:.3f}]")
        vs = ("-" if best_single is None or r["cot"] is None else
              f"{100 * (r['cot'] / best_single['cot'] - 1):+.1f}% ({best_single['run']})")
        out.append(md.row([r["run"], r["schedule"], f"{r['ran']}/{r['episodes']}", cot, vs, f"{r['distance_m']:.1f} m"]))
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    from analysis.render.ramp import figure
    from gait_sweep.policy.export import policy_source

    ap = argparse.ArgumentParser(prog="gait-sweep cheapest-ramp", description=__doc__.split("\n\n")[0])
    ap.add_argument("source", type=Path)
    ap.add_argument("--curves", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--from", dest="lo", type=float, default=0.5)
    ap.add_argument("--to", dest="hi", type=float, default=3.0)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--setting", default=None, help="MODE,ACTION of the curves (default: the policy's)")
    args = ap.parse_args(argv)
    try:
        name, cfg, checkpoint = policy_source(args.source)
        gaits = [m.name for m in cfg.gait.members if m.sequence] if cfg.gait.is_set else []
        if len(gaits) < 2:
            raise ConfigError(f"{args.source}: a policy of one gait ({cfg.gait.name}); the ramp chooses among several")
        # a gait set's rows are labelled <control>_set in the tables (analysis.load.sweep.Job.action)
        mode, action = (args.setting.split(",", 1) if args.setting else (cfg.constraints.name, f"{cfg.control.mode}_set"))
        try:
            curve = pd.read_csv(args.curves)
        except (OSError, pd.errors.ParserError) as exc:
            raise ConfigError(f"--curves {args.curves}: {exc}") from None
        missing = {"mode", "action", "gait", "vx_cmd", "cot_mean", "cot_se", "low_match"} - set(curve.columns)
        if missing:
            raise ConfigError(f"--curves {args.curves}: no column {sorted(missing)[0]} (a speed_curves.csv)")
        curve = curve[(curve["mode"] == mode) & (curve["action"] == action)]
        plan = {"cheapest": ramp_schedule(bands(curve, gaits), args.lo, args.hi, args.duration)}
        plan.update({g: single_gait(g, args.lo, args.hi, args.duration) for g in gaits})
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    results = {}
    for run, schedule in plan.items():
        results[run] = run_schedule(cfg, checkpoint, schedule, source=name)
        print(f"{run}: {results[run].schedule}: ran {results[run].survived}/{results[run].episodes}", flush=True)
    rows = [summary(run, r) for run, r in results.items()]
    (args.out / "ramp.json").write_text(json.dumps({k: dataclasses.asdict(v) for k, v in results.items()}, indent=2))
    (args.out / "ramp.md").write_text(render(rows, cfg.eval.energy))
    figure(results, args.out / "ramp.png")
    print((args.out / "ramp.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
