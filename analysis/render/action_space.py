"""Cost of Transport by action space as Markdown: a summary per gait, action space, budget and
command (the seeds' mean +- std beside the paper's value), and a row per seed and command."""

from __future__ import annotations

import numpy as np

from analysis.compute.action_space import Cell, groups, ordered
from analysis.load.paper import ACTIONS, GAIT_LABELS, paper_cot
from analysis.render import markdown as md
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS


def _cot(value: float | None) -> str:
    return f"{value:.2f}" if value is not None else "-"


def _outcome(c: Cell) -> str:
    return "ran" if c.ran_full else f"{c.abort_reason} at {c.abort_at_s:.2f} s"


def per_seed_table(cells: list[Cell]) -> str:
    lines = md.head(["gait", "actions", "runs", "samples", "seed", "command (m/s)", "outcome", "speed (m/s)",
                     "CoT " + " / ".join(ENERGY_DEFINITIONS)])
    for c in ordered(cells):
        cot = " / ".join(_cot(c.cot.get(d)) for d in ENERGY_DEFINITIONS) if c.ran_full else "-"
        lines.append(md.row([GAIT_LABELS.get(c.gait, c.gait), ACTIONS.get(c.action, c.action), c.source,
                             f"{c.samples / 1e6:.1f}M", c.seed, f"{c.vx:g}", _outcome(c), f"{c.speed:.2f}", cot]))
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
    for g in groups(cells):
        ran = g.ran
        cots = [_mean_std([c.cot[d] for c in ran if c.cot.get(d) is not None]) for d in ENERGY_DEFINITIONS]
        paper = paper_cot(g.cells[0].mode, g.gait, g.vx)
        lines.append(md.row([GAIT_LABELS.get(g.gait, g.gait), ACTIONS.get(g.action, g.action), g.source,
                             f"{g.samples / 1e6:.1f}M", f"{g.vx:g}", f"{len(ran)}/{len(g.cells)}",
                             _mean_std([c.speed for c in ran]), *cots, paper if paper is not None else "-"]))
    return "\n".join(lines)
