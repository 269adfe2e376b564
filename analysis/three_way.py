"""Tables 2-3 three ways: the paper, torque output and PD targets, cell by cell, with the share of the
paper's gap that torque output closes.

    python -m analysis.three_way PD TORQUE [--out FILE.md] [--per-gait-only]

PD and TORQUE are sweep directories or a report's episodes.csv (the PD grid's is
docs/pd_clocked/report/episodes.csv); PD must hold PD-target runs only and TORQUE torque runs only, and
a gait set's runs ("one policy for all gaits") are left out unless asked for, so that the two kinds
of policy never share a cell. A cell is (constraints, gait row, command). Each side gives the CoT
(the episodes' own energy definition, the paper's signed one by default) as the mean over the
episodes that ran the full duration, their count k/n, every seed's value or its fall and when.

Share of the gap = (torque - PD) / (paper - PD), on the two means: 0 where torque output costs what PD
targets cost, 1 where it reaches the paper, above 1 where it costs more than the paper. It is left
out ("-") where a side has no full-length run or the paper's value is within 0.05 of PD's (a gap too
small to share). Reads records only: nothing here simulates.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from analysis.compute.three_way import cells
from analysis.load.results import episodes
from analysis.load.sweep import load_sweep
from analysis.render.three_way import render


class ThreeWayError(Exception):
    """An input that cannot stand on its side of the comparison (the message names it)."""


def load_side(source: Path, action: str, with_sets: bool = False) -> pd.DataFrame:
    """The evaluated episodes of one side: a sweep directory or an episodes.csv, holding `action`
    (pd | torque) runs only; a gait set's runs ("<action>_set") only with `with_sets`."""
    source = Path(source)
    if not source.exists():
        raise ThreeWayError(f"{source}: no such file or directory")
    df = pd.read_csv(source) if source.is_file() else episodes(load_sweep(source))
    sets = {f"{action}_set"}
    wrong = sorted(set(df["action"]) - {action} - sets)
    if wrong:
        raise ThreeWayError(f"{source}: column action holds {wrong}; this side takes {action} runs only")
    return df[df["action"].isin({action} | (sets if with_sets else set()))]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.three_way", description=__doc__.splitlines()[0])
    ap.add_argument("pd", type=Path, help="the PD-target grid: a sweep directory or an episodes.csv")
    ap.add_argument("torque", type=Path, help="the torque-output grid: a sweep directory or an episodes.csv")
    ap.add_argument("--out", type=Path, default=None, help="write the Markdown here (default: stdout)")
    ap.add_argument("--with-sets", action="store_true",
                    help="include gait sets' runs (one policy for all gaits) on both sides")
    args = ap.parse_args(argv)
    try:
        pd_eps = load_side(args.pd, "pd", args.with_sets)
        torque_eps = load_side(args.torque, "torque", args.with_sets)
    except ThreeWayError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    text = render(cells(pd_eps, torque_eps), str(args.pd), str(args.torque))
    if args.out is not None:
        args.out.write_text(text + "\n")
        print(f"written: {args.out}")
    else:
        print(text)


if __name__ == "__main__":
    main()
