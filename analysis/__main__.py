"""`python -m analysis SWEEP_DIR`: build the report (tables, figures, HTML, Markdown) of a sweep.

Re-analysis without simulation: `--source mcap` recomputes every CoT from the per-step logs, under
`--energy` (signed, the paper's; positive; absolute) and `--success` (no_abort; speed:<fraction>).
`python -m analysis REPORT/episodes.csv` rebuilds the tables and the quality targets alone from a report's
episodes (the sweep's run directories need not be at hand), into --out or beside the CSV (summary.md:
all of it on one page); `python -m analysis A/episodes.csv B/episodes.csv --out DIR` merges the reports
of a grid analysed in parts (a job in both is an error); `python -m analysis REPORT/report.md`
writes its report.html beside it, figures and animations linked rather than inlined.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.load.sweep import SweepError
from analysis.report import ANIMATION_FORMATS, build_report, html_from_markdown, tables_from_episodes
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis", description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, nargs="+",
                    help="a multirun directory (or one run directory), a report's report.md, or one or more "
                         "reports' episodes.csv (several: merged into --out)")
    ap.add_argument("--out", type=Path, default=None, help="default: SWEEP_DIR/report[-<source>-<energy>-<rule>]")
    ap.add_argument("--energy", choices=ENERGY_DEFINITIONS, default=None,
                    help="energy definition for CoT (default: each run's eval.energy, signed)")
    ap.add_argument("--success", default="no_abort", help="no_abort | speed:<fraction> (default no_abort)")
    ap.add_argument("--source", choices=["eval", "mcap"], default=None,
                    help="eval.json, or recompute from eval.mcap (default: mcap if --energy/--success given)")
    ap.add_argument("--diagram-speed", type=float, default=1.0, help="command (m/s) of the gait diagrams")
    ap.add_argument("--no-policies", action="store_true",
                    help="leave out the jobs' exported policies (REPORT/policies/<job>/, about 0.3 MB a job)")
    ap.add_argument("--animations", choices=ANIMATION_FORMATS, default="gif",
                    help="the animations' format: gif (plays wherever Markdown does) or mp4 (H.264, about a quarter "
                         "of the size; the HTML page plays it)")
    args = ap.parse_args(argv)
    source = args.source or ("mcap" if (args.energy or args.success != "no_abort") else "eval")
    csvs = [p for p in args.sweep_dir if p.suffix == ".csv"]
    if csvs:
        if len(csvs) != len(args.sweep_dir):
            print("error: several inputs are merged only as reports' episodes.csv, not sweep directories or "
                  "report.md", file=sys.stderr)
            return 2
        if args.source == "mcap" or args.success != "no_abort":
            print("error: --source mcap and --success recompute from a sweep's logs; episodes.csv holds "
                  "its report's outcomes only", file=sys.stderr)
            return 2
        try:
            files = tables_from_episodes(csvs, args.out, args.energy or "signed")
        except (OSError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"tables: {', '.join(str(p) for p in files.values())}")
        return 0
    if len(args.sweep_dir) > 1:
        print("error: one sweep directory or report.md at a time (several inputs: reports' episodes.csv)",
              file=sys.stderr)
        return 2
    args.sweep_dir = args.sweep_dir[0]
    if args.sweep_dir.suffix == ".md":  # a report's Markdown: its HTML beside it, images linked
        try:
            print(f"report: {html_from_markdown(args.sweep_dir)}")
        except OSError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        return 0
    try:
        rep = build_report(args.sweep_dir, args.out, energy=args.energy, success=args.success, source=source,
                           diagram_speed=args.diagram_speed, policies=not args.no_policies,
                           animation_format=args.animations)
    except (SweepError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"report: {rep.files['report.html']} (+ report.md, tables.csv/.md/.tex/.html, {len(rep.figures)} figures)")
    for p in rep.problems:
        print(f"  missing or damaged: {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
