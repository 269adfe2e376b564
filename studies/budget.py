"""How far is a row from its converged number? A long training's checkpoints evaluated along the way.

    gait-sweep budget RUN_DIR [RUN_DIR ...] --out DIR [--at 650,1300,2600]

Each checkpoint of --at (default: the grid's 650 iterations and every doubling of it that the run has
saved, then its last checkpoint) is exported to DIR/<run>/model_<N>/ (policy.onnx, policy.json,
policy.xml: the curve's policies outlive the run) and evaluated there at the run's own evaluation
settings (eval.json; cached, so a rerun while the training goes on only adds the new checkpoints, and
every checkpoint evaluated before, in DIR/<run>/, stays in the table, even once the run has moved on
or its directory is gone).
DIR/budget.csv holds one row per (run, checkpoint, command): samples trained, CoT (signed) with its 95%
interval over the episodes that ran the full duration, speed, gait match, and the change of CoT and
match against the run's previous checkpoint in the list (per doubling, with the default --at);
DIR/budget.md renders it and DIR/budget.png plots CoT and gait match against samples.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import pandas as pd

from analysis.compute.stats import mean_interval
from analysis.render import markdown as md
from gait_sweep.config import Config, ConfigError
from gait_sweep.policy.export import export_policy
from gait_sweep.run.outcome import EvalResult
from gait_sweep.run.rundir import POLICY_ONNX, checkpoints, load_run_config
from studies.convergence import evaluate_cached

FIRST = 650  # the torque grid's budget, in iterations


def planned(run_dir: Path, at: list[int] | None) -> list[Path]:
    """The checkpoints to evaluate: `at` (each must exist), else each FIRST x 2^k saved, then the last."""
    saved = {int(p.stem.split("_")[1]): p for p in checkpoints(run_dir)}
    if not saved:
        raise ConfigError(f"{run_dir}: no checkpoints (model_<N>.pt)")
    if at:
        missing = [n for n in at if n not in saved]
        if missing:
            raise ConfigError(f"--at {','.join(map(str, missing))}: {run_dir} has no model_{missing[0]}.pt "
                              f"(its checkpoints: model_{min(saved)}.pt .. model_{max(saved)}.pt)")
        return [saved[n] for n in at]
    wanted, n = [], FIRST
    while n <= max(saved):  # a resumed run (a kit of its last checkpoint) may lack the earlier ones
        if n in saved:
            wanted.append(n)
        n *= 2
    last = max(saved)
    return [saved[k] for k in wanted + ([last] if last not in wanted else [])]


def evaluated(folder: Path) -> list[int]:
    """The iterations whose exported policy and evaluation a budget folder (DIR/<run>/) already holds."""
    return sorted(int(p.parent.name.split("_")[1]) for p in folder.glob("model_*/eval.json")
                  if (p.parent / POLICY_ONNX).is_file())


def labels(runs: list[tuple[Path, Config]]) -> list[str]:
    """Each run as <gait>_s<seed> (its folder's name where two runs would share one)."""
    short = [f"{cfg.gait.name}_s{cfg.seed}" for _, cfg in runs]
    return [s if short.count(s) == 1 else run.name for (run, _), s in zip(runs, short)]


def evaluate(cfg: Config, checkpoint: Path | None, folder: Path) -> EvalResult:
    """The checkpoint exported to `folder` and evaluated there (cached: None reads the folder), no MCAP."""
    if not (folder / POLICY_ONNX).is_file():
        export_policy(cfg, checkpoint, folder)
    cfg = dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, mcap=False, speeds=None))
    return evaluate_cached(cfg, folder / POLICY_ONNX, folder / "eval.json")


def rows_of(run: str, cfg: Config, iteration: int, result: EvalResult) -> list[dict]:
    samples = (iteration + 1) * cfg.train.num_envs * cfg.train.num_steps_per_env
    rows = []
    for c in result.commands:
        full = [r for r in c.runs if not r.aborted]
        iv = mean_interval([r.cot["signed"] for r in full])
        rows.append({"run": run, "gait": cfg.gait.name, "iteration": iteration, "samples_m": samples / 1e6,
                     "vx": c.vx, "episodes": c.episodes, "ran": len(full), "cot": iv.mean, "cot_low": iv.low,
                     "cot_high": iv.high, "match": c.gait_match,
                     "speed": sum(r.mean_forward_speed for r in full) / len(full) if full else None})
    return rows


def with_changes(df: pd.DataFrame) -> pd.DataFrame:
    """Each row's CoT (percent) and match (absolute) against the run's previous checkpoint at that speed."""
    df = df.sort_values(["run", "vx", "iteration"]).copy()
    by = df.groupby(["run", "vx"])
    df["cot_change_pct"] = 100 * (df["cot"] / by["cot"].shift() - 1)
    df["match_change"] = df["match"] - by["match"].shift()
    return df.sort_values(["run", "iteration", "vx"], ascending=[True, True, False])


def render(df: pd.DataFrame) -> str:
    out = ["CoT (signed; 95% interval over the episodes that ran the full duration), gait match and speed per "
           "checkpoint; changes against the run's previous checkpoint in the table.\n"]
    out += md.head(["run", "iteration", "samples", "vx", "ran", "CoT", "change", "match", "change", "speed"])
    for r in df.itertuples():
        ci = "" if pd.isna(r.cot_low) else f" [{r.cot_low:.3f}, {r.cot_high:.3f}]"
        cot = "n/d" if pd.isna(r.cot) else f"{r.cot:.3f}{ci}"
        pct = "-" if pd.isna(r.cot_change_pct) else f"{r.cot_change_pct:+.1f}%"
        match = "-" if pd.isna(r.match) else f"{r.match:.2f}"
        dm = "-" if pd.isna(r.match_change) else f"{r.match_change:+.2f}"
        speed = "-" if pd.isna(r.speed) else f"{r.speed:.3f}"
        out.append(md.row([r.run, str(r.iteration), f"{r.samples_m:.1f}M", f"{r.vx:g}", f"{r.ran}/{r.episodes}", cot,
                           pct, match, dm, speed]))
    return "\n".join(out) + "\n"


def plot(df: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, (ax_cot, ax_match) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    styles = {3.0: "-", 2.0: "--", 1.0: ":"}
    for i, (run, rows) in enumerate(df.groupby("run", sort=True)):
        colour = f"C{i}"
        for vx, line in rows.groupby("vx"):
            line = line.sort_values("samples_m")
            label = f"{line['gait'].iloc[0]} {vx:g} m/s"
            ax_cot.plot(line["samples_m"], line["cot"], styles.get(vx, "-"), marker="o", color=colour, label=label)
            ax_match.plot(line["samples_m"], line["match"], styles.get(vx, "-"), marker="o", color=colour, label=label)
    for ax, name in ((ax_cot, "CoT (signed)"), (ax_match, "gait match")):
        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())  # 16, 32, 64 rather than 2^4 ...
        ax.set_xlabel("samples trained (millions)")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    ax_match.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep budget", description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--at", default=None, help="checkpoint iterations, comma-separated")
    args = ap.parse_args(argv)
    try:
        at = [int(x) for x in args.at.split(",")] if args.at else None
    except ValueError:
        print(f"error: --at {args.at}: comma-separated iterations", file=sys.stderr)
        return 2
    try:
        plans = [(run, load_run_config(run), planned(run, at)) for run in args.runs]
    except (ConfigError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    rows = []
    names = labels([(run, cfg) for run, cfg, _ in plans])
    for (run, cfg, found), name in zip(plans, names):
        new = {int(c.stem.split("_")[1]): c for c in found}
        for it in sorted(set(new) | set(evaluated(args.out / name))):
            result = evaluate(cfg, new.get(it), args.out / name / f"model_{it}")
            rows += rows_of(name, cfg, it, result)
            print(f"{name} model_{it}: " + ", ".join(
                f"{r['vx']:g} m/s CoT {'n/d' if r['cot'] is None else round(r['cot'], 3)}"
                + ("" if r["match"] is None else f" match {r['match']:.2f}") for r in rows[-len(result.commands):]),
                flush=True)
    df = with_changes(pd.DataFrame(rows))
    df.to_csv(args.out / "budget.csv", index=False)
    (args.out / "budget.md").write_text(render(df))
    plot(df, args.out / "budget.png")
    print(f"{args.out / 'budget.csv'}, {args.out / 'budget.md'}, {args.out / 'budget.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
