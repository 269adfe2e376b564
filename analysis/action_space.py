"""Cost of Transport by action space: the same gaits trained with PD targets and with torques, side by side.

The paper's policy outputs joint torques (Section 3.1); a PD-target policy's CoT is not the same
quantity's estimate, since the PD law's local feedback shapes the torque. This table puts the two
next to each other, per seed and per command, with all three energy definitions (eq. 23 signed, the
positive work, the absolute work), so the gap between our CoTs and the paper's can be attributed.

    python -m analysis.action_space runs/laptop runs/torque/prior runs/torque/prior_none \\
        --gaits none,trot --seeds 0,1

Jobs are grouped by (sweep directory, gait, action space, training budget): a group mixing budgets
would compare different amounts of learning, and two study rows (two sweep directories) differ in
more than the action space, so each gets its own rows.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.compute.action_space import Cell, job_cells
from analysis.load.paper import GAITS
from analysis.load.sweep import SweepError, load_sweep
from analysis.render.action_space import per_seed_table, summary_table


def collect(roots: list[Path], gaits: set[str] | None = None, constraints: str = "soft",
            seeds: set[int] | None = None) -> list[Cell]:
    """Every evaluated cell under the roots (sweeps or runs) with these gaits, constraints and seeds."""
    cells = []
    for root in roots:
        for job in load_sweep(root).jobs:
            if job.mode != constraints or (gaits and job.gait not in gaits) or (seeds and job.seed not in seeds):
                continue
            cells.extend(job_cells(job, str(root)))
    return cells


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m analysis.action_space", description=__doc__.splitlines()[0])
    ap.add_argument("roots", nargs="+", type=Path, help="sweep or run directories (PD and torque jobs)")
    ap.add_argument("--gaits", default="", help="comma-separated gait names (default: all)")
    ap.add_argument("--constraints", default="soft", help="constraint set to compare (default: soft)")
    ap.add_argument("--seeds", default="", help="comma-separated seeds (default: all)")
    args = ap.parse_args(argv)
    known = {g for g, _ in GAITS}
    gaits = {g for g in args.gaits.split(",") if g}
    if gaits - known:
        print(f"error: --gaits: unknown gaits {sorted(gaits - known)}; conf/gait has {sorted(known)}", file=sys.stderr)
        sys.exit(2)
    try:
        seeds = {int(s) for s in args.seeds.split(",") if s}
    except ValueError:
        print(f"error: --seeds: not a comma-separated list of integers: {args.seeds!r}", file=sys.stderr)
        sys.exit(2)
    try:
        cells = collect(args.roots, gaits or None, args.constraints, seeds or None)
    except SweepError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    if not cells:
        print("error: no evaluated job matches (check the roots, --gaits, --constraints, --seeds)", file=sys.stderr)
        sys.exit(2)
    print(summary_table(cells) + "\n\n" + per_seed_table(cells))


if __name__ == "__main__":
    main()
