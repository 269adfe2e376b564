"""Tables 2-3 three ways, the numbers: per (constraints, gait row, command) cell, each side's CoT over
the episodes that ran the full duration, every episode's outcome, and the share of the paper's gap
that torque output closes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from analysis.load.paper import GAITS, PAPER_COMMANDS, paper_cot
from analysis.load.sweep import mode_order

MIN_GAP = 0.05  # paper - PD below this: no share is computed (the ratio would be noise)


@dataclass(frozen=True)
class Outcome:
    """One episode of a side: its CoT where it ran the full duration, else when it fell."""

    seed: int
    ran: bool
    cot: float | None
    fell_at_s: float | None


@dataclass
class Side:
    """One side of one cell."""

    ran: int  # episodes that ran the full duration
    n: int
    cot: float | None  # mean CoT over those
    std: float | None
    outcomes: tuple[Outcome, ...]  # by seed, then episode


def _nan(x) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x))


def side(sel: pd.DataFrame) -> Side:
    ran = sel[sel["success"].astype(bool)]
    cot = ran["cot"].dropna().astype(float)
    outcomes = tuple(Outcome(int(r.seed), bool(r.success), None if _nan(r.cot) else float(r.cot),
                             None if _nan(r.abort_time_s) else float(r.abort_time_s))
                     for r in sel.sort_values(["seed", "episode"]).itertuples())
    return Side(ran=len(ran), n=len(sel), cot=float(cot.mean()) if len(cot) else None,
                std=float(cot.std(ddof=1)) if len(cot) > 1 else None, outcomes=outcomes)


def gap_share(paper: float | None, torque: float | None, pd_cot: float | None) -> float | None:
    """(torque - PD) / (paper - PD), or None where a value is missing or the gap is below MIN_GAP."""
    if paper is None or torque is None or pd_cot is None or abs(paper - pd_cot) < MIN_GAP:
        return None
    return (torque - pd_cot) / (paper - pd_cot)


@dataclass
class Cell:
    mode: str
    gait: str
    vx: float
    paper: float | None
    torque: Side
    pd: Side

    @property
    def share(self) -> float | None:
        return gap_share(self.paper, self.torque.cot, self.pd.cot)


def cells(pd_eps: pd.DataFrame, torque_eps: pd.DataFrame) -> list[Cell]:
    """Every (constraints, gait row, command) either side ran, in the tables' order."""
    both = pd.concat([pd_eps.assign(_side="pd"), torque_eps.assign(_side="torque")], ignore_index=True)
    gaits = [g for g, _ in GAITS] + sorted(set(both["gait"]) - {g for g, _ in GAITS})
    speeds = [c[0] for c in PAPER_COMMANDS] + sorted(set(both["vx_cmd"]) - {c[0] for c in PAPER_COMMANDS},
                                                    reverse=True)
    out = []
    for mode in mode_order(set(both["mode"])):
        for gait in gaits:
            for vx in speeds:
                sel = both[(both["mode"] == mode) & (both["gait"] == gait) & ((both["vx_cmd"] - vx).abs() < 1e-9)]
                if sel.empty:
                    continue
                out.append(Cell(mode, gait, float(vx), paper_cot(mode, gait, vx),
                                torque=side(sel[sel["_side"] == "torque"]), pd=side(sel[sel["_side"] == "pd"])))
    return out
