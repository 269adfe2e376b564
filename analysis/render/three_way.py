"""Tables 2-3 three ways as Markdown: per constraint set, each cell's paper value, both sides' CoT
(mean ± std, k/n ran) and the share of the gap, then every seed's outcome."""

from __future__ import annotations

import pandas as pd

from analysis.compute.three_way import Cell, Outcome, Side
from analysis.load.paper import GAIT_LABELS, MODES
from analysis.load.sweep import mode_order
from analysis.render import markdown as md


def side_text(s: Side) -> str:
    if s.n == 0:
        return "not run"
    if s.cot is None:
        return f"n/d ({s.ran}/{s.n})"
    spread = f" ± {s.std:.2f}" if s.std is not None else ""
    return f"{s.cot:.2f}{spread} ({s.ran}/{s.n})"


def _outcome_text(o: Outcome) -> str:
    if o.ran:
        return f"s{o.seed} " + ("n/d" if o.cot is None else f"{o.cot:.2f}")
    return f"s{o.seed} fell" + ("" if o.fell_at_s is None else f" at {o.fell_at_s:.2f} s")


def seeds_text(s: Side) -> str:
    """Every episode by seed: its CoT, or its fall and when."""
    if s.n == 0:
        return "not run"
    return ", ".join(_outcome_text(o) for o in s.outcomes)


def _share_text(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _share_summary(mine: list[Cell]) -> list[str]:
    shares = [c.share for c in mine if c.share is not None]
    if not shares:
        return []
    inside = sum(0.0 <= s <= 1.0 for s in shares)
    return ["", f"Share of the gap over the {len(shares)} cells with both means: median "
                f"{pd.Series(shares).median():.2f}, range {min(shares):.2f} to {max(shares):.2f}; "
                f"{inside} of {len(shares)} between PD and the paper."]


def render(all_cells: list[Cell], pd_name: str, torque_name: str) -> str:
    lines = [f"CoT over the runs of the full duration, mean ± std (k/n ran); torque output: {torque_name}; "
             f"PD targets: {pd_name}. Share: (torque - PD) / (paper - PD).", ""]
    for mode in mode_order({c.mode for c in all_cells}):
        mine = [c for c in all_cells if c.mode == mode]
        lines += [f"### {MODES.get(mode, f'constraints={mode}')}", ""]
        lines += md.table(["gait", "command (m/s)", "paper", "torque output", "PD targets", "share of the gap"],
                          [(GAIT_LABELS.get(c.gait, c.gait), f"{c.vx:g}", "-" if c.paper is None else f"{c.paper:.2f}",
                            side_text(c.torque), side_text(c.pd), _share_text(c.share)) for c in mine])
        lines += _share_summary(mine)
        lines += ["", "<details><summary>Every seed</summary>", ""]
        lines += md.table(["gait", "command (m/s)", "torque output, per seed", "PD targets, per seed"],
                          [(GAIT_LABELS.get(c.gait, c.gait), f"{c.vx:g}", seeds_text(c.torque), seeds_text(c.pd))
                           for c in mine])
        lines += ["", "</details>", ""]
    return "\n".join(lines)
