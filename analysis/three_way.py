"""Tables 2-3 three ways: the paper, torque output and PD targets, cell by cell, with the share of the
paper's gap that torque output closes.

    python -m analysis.three_way PD TORQUE [--out FILE.md] [--per-gait-only]

PD and TORQUE are sweep directories or a report's episodes.csv (the PD grid's is
docs/example_report/episodes.csv); PD must hold PD-target runs only and TORQUE torque runs only, and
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
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from analysis.load.paper import GAIT_LABELS, GAITS, MODES, PAPER_COMMANDS, paper_cot
from analysis.load.results import episodes
from analysis.load.sweep import load_sweep, mode_order
from analysis.render import markdown as md

MIN_GAP = 0.05  # paper - PD below this: no share is computed (the ratio would be noise)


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


@dataclass
class Side:
    """One side of one cell."""

    ran: int  # episodes that ran the full duration
    n: int
    cot: float | None  # mean CoT over those
    std: float | None
    seeds: str  # every seed: its CoT, or its fall and when

    @property
    def text(self) -> str:
        if self.n == 0:
            return "not run"
        if self.cot is None:
            return f"n/d ({self.ran}/{self.n})"
        spread = f" ± {self.std:.2f}" if self.std is not None else ""
        return f"{self.cot:.2f}{spread} ({self.ran}/{self.n})"


def side(sel: pd.DataFrame) -> Side:
    ran = sel[sel["success"].astype(bool)]
    cot = ran["cot"].dropna().astype(float)
    per_seed = []
    for r in sel.sort_values(["seed", "episode"]).itertuples():
        if bool(r.success) and not _nan(r.cot):
            per_seed.append(f"s{int(r.seed)} {float(r.cot):.2f}")
        elif bool(r.success):
            per_seed.append(f"s{int(r.seed)} n/d")
        else:
            at = "" if _nan(r.abort_time_s) else f" at {float(r.abort_time_s):.2f} s"
            per_seed.append(f"s{int(r.seed)} fell{at}")
    return Side(ran=len(ran), n=len(sel), cot=float(cot.mean()) if len(cot) else None,
                std=float(cot.std(ddof=1)) if len(cot) > 1 else None, seeds=", ".join(per_seed) or "-")


def _nan(x) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x))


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


def _share_text(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def render(all_cells: list[Cell], pd_name: str, torque_name: str) -> str:
    lines = [f"CoT over the runs of the full duration, mean ± std (k/n ran); torque output: {torque_name}; "
             f"PD targets: {pd_name}. Share: (torque - PD) / (paper - PD).", ""]
    for mode in mode_order({c.mode for c in all_cells}):
        mine = [c for c in all_cells if c.mode == mode]
        lines += [f"### {MODES.get(mode, f'constraints={mode}')}", ""]
        lines += md.table(["gait", "command (m/s)", "paper", "torque output", "PD targets", "share of the gap"],
                          [(GAIT_LABELS.get(c.gait, c.gait), f"{c.vx:g}", "-" if c.paper is None else f"{c.paper:.2f}",
                            c.torque.text, c.pd.text, _share_text(c.share)) for c in mine])
        shares = [c.share for c in mine if c.share is not None]
        if shares:
            inside = sum(0.0 <= s <= 1.0 for s in shares)
            lines += ["", f"Share of the gap over the {len(shares)} cells with both means: median "
                          f"{pd.Series(shares).median():.2f}, range {min(shares):.2f} to {max(shares):.2f}; "
                          f"{inside} of {len(shares)} between PD and the paper."]
        lines += ["", "<details><summary>Every seed</summary>", ""]
        lines += md.table(["gait", "command (m/s)", "torque output, per seed", "PD targets, per seed"],
                          [(GAIT_LABELS.get(c.gait, c.gait), f"{c.vx:g}", c.torque.seeds if c.torque.n else "not run",
                            c.pd.seeds if c.pd.n else "not run") for c in mine])
        lines += ["", "</details>", ""]
    return "\n".join(lines)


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
