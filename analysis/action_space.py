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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.load.paper import ACTIONS, GAIT_LABELS, GAITS, paper_cot
from analysis.load.sweep import Job, SweepError, load_sweep
from analysis.render import markdown as md
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS


@dataclass(frozen=True)
class Cell:
    """One job's evaluation at one command."""

    source: str  # the sweep (or run) directory it was found under, as given
    mode: str  # constraints: soft, hard
    gait: str
    action: str  # control.mode
    samples: int  # training budget: envs x steps per env x iterations
    seed: int
    vx: float
    ran_full: bool
    abort: str  # "" when it ran the full duration, else "reason at t s"
    speed: float  # mean forward speed, m/s
    cot: dict[str, float | None]  # per energy definition

    @property
    def group(self) -> tuple[str, str, str, int]:
        return self.source, self.gait, self.action, self.samples


def job_cells(job: Job, source: str) -> list[Cell]:
    if job.eval is None:
        return []
    out = []
    for c in job.eval.commands:
        abort = "" if c.ran_full else f"{c.abort_reasons[0] if c.abort_reasons else 'abort'} at " \
                                      f"{min(c.abort_times_s) if c.abort_times_s else 0.0:.2f} s"
        out.append(Cell(source=source, mode=job.mode, gait=job.gait, action=job.action, samples=job.samples,
                        seed=job.seed, vx=c.vx, ran_full=c.ran_full, abort=abort, speed=c.mean_forward_speed,
                        cot=dict(c.cot)))
    return out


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


def _order(cells: list[Cell]) -> list[Cell]:
    rank = {g: i for i, (g, _) in enumerate(GAITS)}
    actions = list(ACTIONS)
    return sorted(cells, key=lambda c: (rank.get(c.gait, 99), c.samples,
                                        actions.index(c.action) if c.action in actions else 9, c.source,
                                        c.seed, c.vx))


def _cot(value: float | None) -> str:
    return f"{value:.2f}" if value is not None else "-"


def per_seed_table(cells: list[Cell]) -> str:
    lines = md.head(["gait", "actions", "runs", "samples", "seed", "command (m/s)", "outcome", "speed (m/s)",
                     "CoT " + " / ".join(ENERGY_DEFINITIONS)])
    for c in _order(cells):
        cot = " / ".join(_cot(c.cot.get(d)) for d in ENERGY_DEFINITIONS) if c.ran_full else "-"
        lines.append(md.row([GAIT_LABELS.get(c.gait, c.gait), ACTIONS.get(c.action, c.action), c.source,
                             f"{c.samples / 1e6:.1f}M", c.seed, f"{c.vx:g}", "ran" if c.ran_full else c.abort,
                             f"{c.speed:.2f}", cot]))
    return "\n".join(lines)


def _mean_std(values: list[float]) -> str:
    if not values:
        return "-"
    return f"{np.mean(values):.2f} +- {np.std(values):.2f}" if len(values) > 1 else f"{values[0]:.2f}"


def summary_table(cells: list[Cell]) -> str:
    """Per gait, action space, budget and command: the seeds' mean +- std CoT over the cells that ran
    the full duration (k/n of them), per energy definition, beside the paper's (signed) value."""
    lines = md.head(["gait", "actions", "runs", "samples", "command (m/s)", "ran (k/n)", "speed (m/s)",
                     *(f"CoT {d}" for d in ENERGY_DEFINITIONS), "paper"])
    groups: dict[tuple, list[Cell]] = {}
    for c in _order(cells):
        groups.setdefault((c.group, c.vx), []).append(c)
    for ((source, gait, action, samples), vx), group in groups.items():
        ran = [c for c in group if c.ran_full]
        cots = [_mean_std([c.cot[d] for c in ran if c.cot.get(d) is not None]) for d in ENERGY_DEFINITIONS]
        paper = paper_cot(group[0].mode, gait, vx)
        lines.append(md.row([GAIT_LABELS.get(gait, gait), ACTIONS.get(action, action), source, f"{samples / 1e6:.1f}M",
                             f"{vx:g}", f"{len(ran)}/{len(group)}", _mean_std([c.speed for c in ran]), *cots,
                             paper if paper is not None else "-"]))
    return "\n".join(lines)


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
