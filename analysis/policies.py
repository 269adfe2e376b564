"""One policy for all gaits against one policy per gait, cell by cell.

    python -m analysis.policies PER_GAIT ONE_POLICY [--held-out bound] [--out FILE.md]
    python -m analysis.policies --teachers DISTILLED [--held-out bound] [--out FILE.md]

PER_GAIT and ONE_POLICY are sweep directories or a report's episodes.csv (the per-gait grid's is
docs/example_report/episodes.csv). A cell is (constraints, gait row, command); for each side it gives
every seed's gait match, the episodes that ran their 10 s (k/n), the mean forward speed of those, and
the CoT (the episodes' own energy definition) over those 10 s runs only, falls counted beside it. The
targets of the comparison follow; --held-out NAME adds each ONE_POLICY job's eval_gait_NAME.json (a
gait the policy never trained on). --teachers compares a distilled sweep (train=distill) with its own
teachers, read from each job's teachers.json and the eval.json beside each teacher's policy.json.
Reads records only: nothing here simulates.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from analysis.compute.policies import comparison_rows, targets
from analysis.load.results import episodes
from analysis.load.sweep import SweepError, load_sweep, teacher_seeds, teachers_of
from analysis.render.policies import render


def load_episodes(source: Path) -> pd.DataFrame:
    """The evaluated episodes of a sweep directory, or of an episodes.csv a report wrote."""
    source = Path(source)
    if source.is_file():
        return pd.read_csv(source)
    return episodes(load_sweep(source))


def held_out_rows(one_sweep: Path, name: str) -> list[dict]:
    """Each job's evaluation on gait `name` (eval_gait_<name>.json, any duration prefix)."""
    from gait_sweep.run.rundir import read_eval

    rows = []
    for job in load_sweep(one_sweep).jobs:
        for path in sorted(job.dir.glob(f"eval*_gait_{name}.json")):
            ev = read_eval(path)
            for c in ev.commands:
                rows.append({"job": job.name, "mode": job.mode, "seed": job.seed, "vx": c.vx,
                             "match": c.gait_match, "ran": f"{c.success}/{c.episodes}", "speed": c.mean_forward_speed,
                             "cot": c.tracked_cot(ev.energy_default, ev.speed_fraction), "file": path.name})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.policies", description=__doc__.splitlines()[0])
    ap.add_argument("per_gait", type=Path, nargs="?", help="the per-gait grid: a sweep directory or an episodes.csv")
    ap.add_argument("one_policy", type=Path, nargs="?", help="the one-policy grid: a sweep directory or an episodes.csv")
    ap.add_argument("--teachers", type=Path, default=None, metavar="DISTILLED",
                    help="a distilled sweep or run against its own teachers (their eval.json files), in place of both")
    ap.add_argument("--held-out", default=None, help="a gait name: add each job's eval_gait_<name>.json")
    ap.add_argument("--out", type=Path, default=None, help="write the Markdown here (default: print it)")
    args = ap.parse_args(argv)
    if args.teachers is not None:
        if args.per_gait or args.one_policy:
            ap.error("--teachers DISTILLED takes the place of PER_GAIT and ONE_POLICY")
        args.one_policy = args.teachers
    elif args.one_policy is None:
        ap.error("PER_GAIT and ONE_POLICY, or --teachers DISTILLED")
    try:
        text = _comparison(args)
        if args.out:
            args.out.write_text(text)
    except (SweepError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.out:
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0


def _comparison(args: argparse.Namespace) -> str:
    if args.teachers is not None:
        teachers = teachers_of(args.teachers)
        per_gait, pairs = episodes(teachers), teacher_seeds(args.teachers, teachers)
    else:
        per_gait, pairs = load_episodes(args.per_gait), None
    one = load_episodes(args.one_policy)
    held = held_out_rows(args.one_policy, args.held_out) if args.held_out and args.one_policy.is_dir() else []
    return render(comparison_rows(per_gait, one), targets(per_gait, one, pairs), held, args.held_out)


if __name__ == "__main__":
    sys.exit(main())
