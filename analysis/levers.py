"""`gait-sweep levers [LABEL=]SOURCE ...`: the lever table of one or more sweeps or reports' episodes.csv,
each one lever (its label: the name given, else the directory's), every gait row and seed of it.

    gait-sweep levers grid=docs/torque_grid/episodes.csv gait_error=runs/lever_gait_error \
        --gaits half_bound,rotary_gallop --mode soft --out docs/results/levers/table.md
    gait-sweep levers grid=docs/torque_grid/episodes.csv gait_error=runs/lever_gait_error --baseline grid

--baseline LABEL adds the regression check: each other lever's match at 1 m/s on the gaits LABEL ran
too, kept when no lower than LABEL's lowest seed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from analysis.compute.levers import GaitTargets, footfall_sampling, regressions, seed_rows, seed_verdicts
from analysis.load.results import episodes, read_episodes
from analysis.load.sweep import SweepError, load_sweep
from analysis.render.levers import regression_table, sampling_note, seed_table, verdict_table


def lever_episodes(sources: list[str]) -> pd.DataFrame:
    frames = []
    for source in sources:
        label, sep, path = source.partition("=")
        path = Path(path if sep else label)
        df = read_episodes([path]) if path.suffix == ".csv" else episodes(load_sweep(path))
        frames.append(df.assign(lever=label if sep else path.name))
    return pd.concat(frames, ignore_index=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gait-sweep levers", description=__doc__.splitlines()[0])
    ap.add_argument("sweeps", nargs="+", help="[LABEL=]SOURCE, one per lever: a sweep directory, a folder of exported "
                                              "policies with their eval.json, or an episodes.csv; a label given twice "
                                              "is one lever")
    ap.add_argument("--gaits", help="only these gait rows (comma-separated)")
    ap.add_argument("--mode", help="only this constraint mode (soft or hard)")
    ap.add_argument("--out", type=Path, help="write the Markdown here (and the per-seed CSV beside it)")
    ap.add_argument("--baseline", help="a lever's label: every other lever's gaits that it ran too are checked "
                                       "against its match (a regression check)")
    args = ap.parse_args(argv)
    try:
        df = lever_episodes(args.sweeps)
    except (SweepError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.gaits:
        df = df[df["gait"].isin(args.gaits.split(","))]
    if args.mode:
        df = df[df["mode"] == args.mode]
    if df.empty:
        print(f"error: {', '.join(args.sweeps)}: no evaluated episode of the gaits and mode asked for", file=sys.stderr)
        return 2
    rows = seed_rows(df)
    if args.baseline and args.baseline not in set(rows["lever"]):
        print(f"error: --baseline: no lever labelled {args.baseline!r} (the levers: {', '.join(dict.fromkeys(rows['lever']))})",
              file=sys.stderr)
        return 2
    verdicts = seed_verdicts(rows)
    text = ["### Every seed", "", sampling_note(footfall_sampling(df)), "", *seed_table(rows, verdicts), "",
            "### Seeds that meet each gait target",
            "", *verdict_table(verdicts), ""]
    if args.baseline:
        t = GaitTargets()
        text += [f"### Against {args.baseline}: does the lever keep each gait's match?", "",
                 *regression_table(regressions(rows, args.baseline, t), args.baseline, t.match_speed), ""]
    text = "\n".join(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        rows.to_csv(args.out.with_suffix(".csv"), index=False)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
